# The dashboard server: HTTP (cpp-httplib), WebSocket (websocketpp + standalone asio),
# the SQLite store, the missions and jobs services.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(SQLITE REQUIRED IMPORTED_TARGET sqlite3)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # HTTPS (httplib) and WSS (asio's ssl) with --tls-cert
add_library(lakewatch_server STATIC
  api/api_json.cc
  api/job_types.cc
  api/mission_types.cc
  api/run_labels.cc
  common/identifier.cc
  common/policy_cache.cc
  common/stop_signals.cc
  common/tar_archive.cc
  http/api_server.cc
  http/http_support.cc
  http/job_routes.cc
  http/link_routes.cc
  http/server_routes.cc
  http/mission_routes.cc
  http/connection_pool.cc
  http/frame_cache.cc
  http/guarded_server.cc
  http/ws_hub.cc
  jobs/cluster_record.cc
  jobs/cluster_runs.cc
  jobs/cluster_settings.cc
  jobs/cluster_task.cc
  jobs/job_recorder.cc
  jobs/job_runs.cc
  jobs/job_service.cc
  jobs/job_spec.cc
  jobs/job_store.cc
  jobs/slurm.cc
  link/field_link.cc
  link/link_json.cc
  link/tlog_replay.cc
  link/vehicle_link.cc
  missions/field_reading.cc
  missions/field_service.cc
  missions/map_preview.cc
  missions/map_upload.cc
  missions/mission.cc
  missions/mission_exports.cc
  missions/mission_field.cc
  missions/mission_spec.cc
  missions/mission_service.cc
  store/database.cc
  store/listing.cc
  store/schema.cc
)
target_include_directories(lakewatch_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lakewatch_server PUBLIC lakewatch_evaluation lakewatch_render lakewatch_rl
                      lakewatch_planners lakewatch_mavlink lakewatch_core PkgConfig::HTTPLIB PkgConfig::SQLITE
                      OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
target_compile_definitions(lakewatch_server PRIVATE LAKEWATCH_VERSION="${PROJECT_VERSION}"
                           ASIO_STANDALONE)

# The one binary: `lakewatch <subcommand>`.
add_library(lakewatch_cli STATIC
  cli/average_command.cc
  cli/flags.cc
  cli/environment_flags.cc
  cli/evaluate_command.cc
  cli/field_sim_command.cc
  cli/field_simulator.cc
  cli/figures_command.cc
  cli/jobs_command.cc
  cli/merge_command.cc
  cli/mission_command.cc
  cli/planner_flags.cc
  cli/progress_bar.cc
  cli/render_command.cc
  cli/serve_command.cc
  cli/train_command.cc
)
target_include_directories(lakewatch_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lakewatch_cli PUBLIC lakewatch_server lakewatch_evaluation lakewatch_render lakewatch_rl lakewatch_planners
                      lakewatch_core)
target_compile_definitions(lakewatch_cli PRIVATE
  LAKEWATCH_VERSION="${PROJECT_VERSION}" LAKEWATCH_DEFAULT_WEB_DIR="${CMAKE_SOURCE_DIR}/web")

add_executable(lakewatch cli/main.cc)
target_link_libraries(lakewatch PRIVATE lakewatch_cli)
target_compile_definitions(lakewatch PRIVATE LAKEWATCH_VERSION="${PROJECT_VERSION}")
set_target_properties(lakewatch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
