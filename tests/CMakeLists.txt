find_package(GTest REQUIRED)
include(GoogleTest)

# One executable for the whole suite keeps link time low; tests mirror the source tree.
add_executable(lakewatch_tests
  engine/core/action_mask_test.cc
  engine/core/action_test.cc
  engine/core/config_test.cc
  engine/core/json_reader_test.cc
  engine/core/episode_test.cc
  engine/core/foveated_view_test.cc
  engine/core/geo_polygon_test.cc
  engine/core/json_file_test.cc
  engine/core/gp_surrogate_test.cc
  engine/core/ground_truth_test.cc
  engine/core/knowledge_map_test.cc
  engine/core/lake_generator_test.cc
  engine/core/map_library_test.cc
  engine/core/metrics_test.cc
  engine/core/observation_test.cc
  engine/core/reward_test.cc
  engine/core/rng_test.cc
  engine/core/sensor_test.cc
  engine/evaluation/evaluation_test.cc
  engine/evaluation/partial_result_test.cc
  engine/planners/lawn_mower_test.cc
  engine/render/chart_test.cc
  engine/render/episode_frame_test.cc
  engine/render/map_renderer_test.cc
  engine/rl/bundled_policy_test.cc
  engine/rl/ddqn_learner_test.cc
  engine/rl/ddqn_trainer_test.cc
  engine/rl/distributed_training_test.cc
  engine/rl/replay_buffer_test.cc
  engine/planners/pso_test.cc
  engine/planners/random_walker_test.cc
  server/cli/evaluate_command_test.cc
  server/cli/flags_test.cc
  server/cli/mission_command_test.cc
  server/cli/render_command_test.cc
  server/cli/train_command_test.cc
  server/http/api_server_test.cc
  server/http/field_mission_test.cc
  server/http/restart_test.cc
  server/store/database_test.cc
  server/store/schema_test.cc
)
target_include_directories(lakewatch_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lakewatch_tests PRIVATE lakewatch_cli lakewatch_server lakewatch_evaluation lakewatch_render lakewatch_rl
                      lakewatch_planners lakewatch_core
                      GTest::gtest_main Threads::Threads)
# The reference grids are test fixtures, read in place (never copied into the repo).
get_filename_component(LAKEWATCH_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
target_compile_definitions(lakewatch_tests PRIVATE
  LAKEWATCH_SHARED_DIR="${LAKEWATCH_SHARED_DIR}"
  LAKEWATCH_TEST_BINARY="$<TARGET_FILE:lakewatch>"
  LAKEWATCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ASIO_STANDALONE)
add_dependencies(lakewatch_tests lakewatch)
if(LAKEWATCH_SANITIZE)
  # OSMesa keeps per-thread state it never frees (not ours to fix): LeakSanitizer is told so.
  gtest_discover_tests(lakewatch_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT
                       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
else()
  gtest_discover_tests(lakewatch_tests DISCOVERY_TIMEOUT 60)
endif()

# The web frontend in a real browser (Debian's Chromium + playwright-core from npm, which
# scripts/setup installs into tests/web/node_modules).
find_program(LAKEWATCH_NODE node REQUIRED)
add_test(NAME Web.Dashboard
         COMMAND ${LAKEWATCH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard.test.mjs)
set_tests_properties(Web.Dashboard PROPERTIES TIMEOUT 600
                     ENVIRONMENT "LAKEWATCH_BINARY=$<TARGET_FILE:lakewatch>")
