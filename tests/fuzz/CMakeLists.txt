# The fuzz targets, one per parser, one for the HTTP request path and one for the
# WebSocket frame path. With LAKEWATCH_FUZZ
# (clang, `make fuzz`) each links libFuzzer; otherwise each links replay_main.cc, and ctest
# runs it on its committed corpus (corpus/TARGET: seeds and past findings) and 20 000
# inputs mutated from it: the short run in `make test`.
set(LAKEWATCH_FUZZ_TARGETS
    json_text environment_config grid_map evaluation_document training_config policy_header
    checkpoint actor_message mission_spec field_reading job_spec http_request ws_frame mavlink)
add_custom_target(fuzz_targets)
foreach(target ${LAKEWATCH_FUZZ_TARGETS})
  if(LAKEWATCH_FUZZ)
    add_executable(fuzz_${target} ${target}_fuzz.cc)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${target} ${target}_fuzz.cc replay_main.cc)
    # ws_frame's inputs go over a loopback socket (about a millisecond each): fewer of them.
    set(mutations 20000)
    if(target STREQUAL "ws_frame")
      set(mutations 3000)
    endif()
    add_test(NAME Fuzz.${target}
             COMMAND fuzz_${target} --mutations ${mutations} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  endif()
  target_include_directories(fuzz_${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(fuzz_${target} PRIVATE lakewatch_server)
  add_dependencies(fuzz_targets fuzz_${target})
endforeach()
