# Engine core: simulation, GP surrogate, observation, reward, masking, metrics.
# No torch, httplib or GL here (docs/architecture.md).
add_library(lakewatch_core STATIC
  core/action.cc
  core/action_mask.cc
  core/atomic_file.cc
  core/config.cc
  core/episode.cc
  core/episode_record.cc
  core/foveated_view.cc
  core/grid_symmetry.cc
  core/geo_polygon.cc
  core/gp_model.cc
  core/gp_surrogate.cc
  core/sparse_gp.cc
  core/grid_map.cc
  core/json_file.cc
  core/keep_freed_memory.cc
  core/json_reader.cc
  core/ground_truth.cc
  core/knowledge_map.cc
  core/lake_generator.cc
  core/map_library.cc
  core/metrics.cc
  core/observation.cc
  core/reward.cc
  core/rng.cc
  core/scenario.cc
  core/sensor.cc
  core/sweep_grid.cc
)
target_include_directories(lakewatch_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lakewatch_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(lakewatch_core PRIVATE
  LAKEWATCH_DEFAULT_MAPS_DIR="${LAKEWATCH_MAPS_DIR}")

# MAVLink v2: framing, the messages the field link uses, the mission protocol (pure C++).
add_library(lakewatch_mavlink STATIC
  mavlink/frame.cc
  mavlink/messages.cc
  mavlink/mission_transfer.cc
  mavlink/tlog.cc
)
target_include_directories(lakewatch_mavlink PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Planners: the heuristics behind one interface (the DDQN planner lives in lakewatch_rl).
add_library(lakewatch_planners STATIC
  planners/lawn_mower.cc
  planners/run_episode.cc
  planners/planner.cc
  planners/planner_factory.cc
  planners/pso.cc
  planners/random_walker.cc
)
target_include_directories(lakewatch_planners PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lakewatch_planners PUBLIC lakewatch_core)

# Evaluation harness: episodes in parallel, Table-4 aggregation, reports.
add_library(lakewatch_evaluation STATIC
  evaluation/evaluation.cc
  evaluation/evaluation_json.cc
  evaluation/evaluation_report.cc
  evaluation/paired_comparison.cc
  evaluation/partial_result.cc
)
target_include_directories(lakewatch_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lakewatch_evaluation PUBLIC lakewatch_planners lakewatch_core Threads::Threads)

# Reinforcement learning: the only library that includes torch (only in its .cc files).
find_package(Torch REQUIRED)
add_library(lakewatch_rl STATIC
  rl/ddqn_learner.cc
  rl/ddqn_planner.cc
  rl/actor_message.cc
  rl/ddqn_trainer.cc
  rl/trainer_state.cc
  rl/training_json.cc
  rl/distributed_training.cc
  rl/policy_header.cc
  rl/policy_library.cc
  rl/policy_average.cc
  rl/q_network.cc
  rl/training_run.cc
  rl/training_sweep.cc
  rl/replay_buffer.cc
)
target_include_directories(lakewatch_rl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# torch's headers as system headers: their warnings are not ours to fix.
target_include_directories(lakewatch_rl SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(lakewatch_rl PUBLIC lakewatch_planners lakewatch_core PRIVATE ${TORCH_LIBRARIES})
target_compile_definitions(lakewatch_rl PRIVATE
  LAKEWATCH_DEFAULT_POLICIES_DIR="${LAKEWATCH_POLICIES_DIR}"
  USE_C10D_GLOO)  # ProcessGroupGloo is declared only with it (Debian's libtorch has Gloo)

# Off-screen rendering: the only library that includes GL (OSMesa, llvmpipe).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
add_library(lakewatch_render STATIC
  render/chart.cc
  render/colormap.cc
  render/drawing.cc
  render/episode_frame.cc
  render/episode_frame_json.cc
  render/figure_export.cc
  render/figure_set.cc
  render/image.cc
  render/map_renderer.cc
  render/offscreen_context.cc
  render/text.cc
)
target_include_directories(lakewatch_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lakewatch_render PUBLIC lakewatch_evaluation lakewatch_core PRIVATE PkgConfig::OSMESA PNG::PNG
                      Freetype::Freetype)
