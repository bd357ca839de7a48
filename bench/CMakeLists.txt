find_package(benchmark REQUIRED)
add_executable(lakewatch_bench
  episode_step_bench.cc
  evaluation_bench.cc
  field_bench.cc
  gp_surrogate_bench.cc
  link_bench.cc
  render_bench.cc
  rl_bench.cc
  runs_table_bench.cc
  server_bench.cc
)
get_filename_component(LAKEWATCH_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
target_compile_definitions(lakewatch_bench PRIVATE
  LAKEWATCH_SHARED_DIR="${LAKEWATCH_SHARED_DIR}" LAKEWATCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  LAKEWATCH_BINARY_DIR="${CMAKE_BINARY_DIR}"
  ASIO_STANDALONE)
target_link_libraries(lakewatch_bench PRIVATE lakewatch_cli lakewatch_server lakewatch_evaluation lakewatch_render lakewatch_rl lakewatch_planners lakewatch_core benchmark::benchmark
                      benchmark::benchmark_main)
