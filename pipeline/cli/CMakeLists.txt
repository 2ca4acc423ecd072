add_executable(dltsync main.cc options.cc calibrate_command.cc sync_command.cc reconstruct_command.cc
               render_command.cc detect_command.cc run_command.cc tags_command.cc interop_commands.cc)
target_link_libraries(dltsync PRIVATE dltsync_pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
# build/pipeline/dltsync, where the scripts and the README say it is.
set_target_properties(dltsync PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/pipeline)
