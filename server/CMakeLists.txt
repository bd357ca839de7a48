# The one binary: `lakewatch <subcommand>`.
add_library(lakewatch_cli STATIC
  cli/flags.cc
  cli/environment_flags.cc
  cli/evaluate_command.cc
  cli/figures_command.cc
  cli/mission_command.cc
  cli/planner_flags.cc
  cli/progress_bar.cc
  cli/render_command.cc
  cli/train_command.cc
)
target_include_directories(lakewatch_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lakewatch_cli PUBLIC lakewatch_evaluation lakewatch_render lakewatch_rl lakewatch_planners
                      lakewatch_core)
target_compile_definitions(lakewatch_cli PRIVATE
  LAKEWATCH_VERSION="${PROJECT_VERSION}")

add_executable(lakewatch cli/main.cc)
target_link_libraries(lakewatch PRIVATE lakewatch_cli)
target_compile_definitions(lakewatch PRIVATE LAKEWATCH_VERSION="${PROJECT_VERSION}")
set_target_properties(lakewatch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
