find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per library, each linking only what its library needs: a core test links
# no torch, GL, SQLite or httplib. Tests mirror the source tree.
get_filename_component(LAKEWATCH_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
function(lakewatch_test_binary name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBRARIES} GTest::gtest_main Threads::Threads)
  # The reference grids are test fixtures, read in place (never copied into the repo).
  target_compile_definitions(${name} PRIVATE
    LAKEWATCH_SHARED_DIR="${LAKEWATCH_SHARED_DIR}"
    LAKEWATCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(LAKEWATCH_SANITIZE)
    # OSMesa keeps per-thread state it never frees (not ours to fix): LeakSanitizer is told so.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT
                         "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# The core's tests also run whole episodes with the planners (pure C++ as well).
lakewatch_test_binary(lakewatch_core_tests
  SOURCES
    engine/core/action_mask_test.cc
    engine/core/action_test.cc
    engine/core/config_test.cc
    engine/core/episode_test.cc
    engine/core/foveated_view_test.cc
    engine/core/grid_symmetry_test.cc
    engine/core/geo_polygon_test.cc
    engine/core/gp_surrogate_test.cc
    engine/core/sparse_gp_test.cc
    engine/core/ground_truth_test.cc
    engine/core/json_file_test.cc
    engine/core/json_reader_test.cc
    engine/core/knowledge_map_test.cc
    engine/core/lake_generator_test.cc
    engine/core/map_library_test.cc
    engine/core/metrics_test.cc
    engine/core/observation_test.cc
    engine/core/reward_test.cc
    engine/core/rng_test.cc
    engine/core/sensor_test.cc
  LIBRARIES lakewatch_planners lakewatch_core)
lakewatch_test_binary(lakewatch_mavlink_tests
  SOURCES
    engine/mavlink/frame_test.cc
    engine/mavlink/mission_transfer_test.cc
    engine/mavlink/tlog_test.cc
  LIBRARIES lakewatch_mavlink)
lakewatch_test_binary(lakewatch_planners_tests
  SOURCES
    engine/planners/lawn_mower_test.cc
    engine/planners/pso_test.cc
    engine/planners/random_walker_test.cc
  LIBRARIES lakewatch_planners lakewatch_core)
lakewatch_test_binary(lakewatch_evaluation_tests
  SOURCES
    engine/evaluation/evaluation_test.cc
    engine/evaluation/paired_comparison_test.cc
    engine/evaluation/partial_result_test.cc
  LIBRARIES lakewatch_evaluation lakewatch_planners lakewatch_core)
lakewatch_test_binary(lakewatch_render_tests
  SOURCES
    engine/render/chart_test.cc
    engine/render/figure_export_test.cc
    engine/render/episode_frame_test.cc
    engine/render/map_renderer_test.cc
  LIBRARIES lakewatch_render lakewatch_core)
# The bundled policies are judged against the heuristics: the evaluation harness too.
lakewatch_test_binary(lakewatch_rl_tests
  SOURCES
    engine/rl/bundled_policy_test.cc
    engine/rl/clocked_network_test.cc
    engine/rl/ddqn_learner_test.cc
    engine/rl/ddqn_trainer_test.cc
    engine/rl/ensemble_planner_test.cc
    engine/rl/distributed_training_test.cc
    engine/rl/policy_average_test.cc
    engine/rl/replay_buffer_test.cc
    engine/rl/training_sweep_test.cc
    engine/rl/uncertainty_network_test.cc
  LIBRARIES lakewatch_rl lakewatch_evaluation lakewatch_planners lakewatch_core)
# The server and the CLI: a real listening server, a real SQLite file, the real binary.
lakewatch_test_binary(lakewatch_server_tests
  SOURCES
    server/cli/average_command_test.cc
    server/cli/evaluate_command_test.cc
    server/cli/flags_test.cc
    server/cli/mission_command_test.cc
    server/cli/progress_bar_test.cc
    server/cli/render_command_test.cc
    server/cli/train_command_test.cc
    server/http/api_server_test.cc
    server/jobs/cluster_test.cc
    server/link/field_link_restart_test.cc
    server/link/tlog_replay_test.cc
    server/jobs/job_pace_test.cc
    server/http/field_mission_test.cc
    server/http/full_disk_test.cc
    server/http/sweep_job_test.cc
    server/http/restart_test.cc
    server/http/request_limits_test.cc
    server/http/ws_hub_test.cc
    server/store/database_test.cc
    server/store/schema_test.cc
  LIBRARIES lakewatch_cli lakewatch_server lakewatch_evaluation lakewatch_render lakewatch_rl
            lakewatch_planners lakewatch_core)
target_compile_definitions(lakewatch_server_tests PRIVATE
  LAKEWATCH_TEST_BINARY="$<TARGET_FILE:lakewatch>" ASIO_STANDALONE)
add_dependencies(lakewatch_server_tests lakewatch)
# distributed_training_test runs the real binary's actors.
target_compile_definitions(lakewatch_rl_tests PRIVATE LAKEWATCH_TEST_BINARY="$<TARGET_FILE:lakewatch>")
add_dependencies(lakewatch_rl_tests lakewatch)

# The web frontend in a real browser (Debian's Chromium + playwright-core from npm, which
# scripts/setup installs into tests/web/node_modules).
find_program(LAKEWATCH_NODE node REQUIRED)
# Under the sanitizers the server is several times slower: the browser tests' waits scale,
# and the real binary they start reads the same leak suppressions as the test binaries.
set(LAKEWATCH_WEB_ENV "LAKEWATCH_BINARY=$<TARGET_FILE:lakewatch>")
set(LAKEWATCH_WEB_TIMEOUT 600)
if(LAKEWATCH_SANITIZE)
  list(APPEND LAKEWATCH_WEB_ENV "LAKEWATCH_TEST_SLOWDOWN=4"
       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  set(LAKEWATCH_WEB_TIMEOUT 2400)
endif()
add_test(NAME Web.Dashboard
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard.test.mjs)
set_tests_properties(Web.Dashboard PROPERTIES TIMEOUT ${LAKEWATCH_WEB_TIMEOUT}
                     ENVIRONMENT "${LAKEWATCH_WEB_ENV}")
# The same page against a server that needs its token: sign in, run, stream, train.
add_test(NAME Web.SignIn
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/signin.test.mjs)
set_tests_properties(Web.SignIn PROPERTIES TIMEOUT ${LAKEWATCH_WEB_TIMEOUT}
                     ENVIRONMENT "${LAKEWATCH_WEB_ENV}")
# The runs tables against more runs than a page: newest first, paging, the empty state.
add_test(NAME Web.RunsTables
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/runs_tables.test.mjs)
set_tests_properties(Web.RunsTables PROPERTIES TIMEOUT ${LAKEWATCH_WEB_TIMEOUT}
                     ENVIRONMENT "${LAKEWATCH_WEB_ENV}")
# The loop the dashboard exists for: a trained policy picked by name, its mission, its
# evaluation; mission states and end reasons; the lost-server banner across a restart.
add_test(NAME Web.Workflow
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/workflow.test.mjs)
set_tests_properties(Web.Workflow PROPERTIES TIMEOUT ${LAKEWATCH_WEB_TIMEOUT}
                     ENVIRONMENT "${LAKEWATCH_WEB_ENV}")
# Every page at 390 px (no sideways scroll), by keyboard (skip link, focus), and audited by
# axe-core (npm) with no serious or critical finding.
add_test(NAME Web.Access
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/access.test.mjs)
set_tests_properties(Web.Access PROPERTIES TIMEOUT ${LAKEWATCH_WEB_TIMEOUT}
                     ENVIRONMENT "${LAKEWATCH_WEB_ENV}")
# The charts' tick arithmetic (no browser).
# The MAVLink codec against node-mavlink (an independent implementation), message by message.
add_executable(codec_vectors engine/mavlink/codec_vectors_main.cc)
target_link_libraries(codec_vectors PRIVATE lakewatch_mavlink nlohmann_json::nlohmann_json)
add_test(NAME Mavlink.CodecAgreesWithNodeMavlink
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/engine/mavlink/codec_crosscheck.mjs)
set_tests_properties(Mavlink.CodecAgreesWithNodeMavlink PROPERTIES
                     ENVIRONMENT "CODEC_VECTORS=$<TARGET_FILE:codec_vectors>")
# Four fake ArduPilot boats (scripts/fake-rover) driven over MAVLink by the server's link.
add_test(NAME Field.MavlinkLink
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/field_link.test.mjs)
set_tests_properties(Field.MavlinkLink PROPERTIES TIMEOUT ${LAKEWATCH_WEB_TIMEOUT}
                     ENVIRONMENT "${LAKEWATCH_WEB_ENV}")
add_test(NAME Web.Chart COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/chart.test.mjs)
# Over TLS: behind nginx running scripts/deploy/nginx-lakewatch.conf, and with serve's own
# certificate; https pages, wss streams.
add_test(NAME Web.Tls COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/tls.test.mjs)
set_tests_properties(Web.Tls PROPERTIES TIMEOUT ${LAKEWATCH_WEB_TIMEOUT}
                     ENVIRONMENT "${LAKEWATCH_WEB_ENV}")
# The README and the manual against the tree and the binary's --help; the README's tour run
# as written against the server `make run` starts.
add_test(NAME Docs.Manual COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/docs/docs.test.mjs)
add_test(NAME Docs.Tour COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/docs/tour.test.mjs)
set_tests_properties(Docs.Manual Docs.Tour PROPERTIES TIMEOUT ${LAKEWATCH_WEB_TIMEOUT}
                     ENVIRONMENT "${LAKEWATCH_WEB_ENV}")
add_subdirectory(fuzz)
