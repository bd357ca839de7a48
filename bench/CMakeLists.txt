find_package(benchmark REQUIRED)
add_executable(lakewatch_bench
  episode_step_bench.cc
  gp_surrogate_bench.cc
)
target_link_libraries(lakewatch_bench PRIVATE lakewatch_planners lakewatch_core benchmark::benchmark
                      benchmark::benchmark_main)
