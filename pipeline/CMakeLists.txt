add_executable(dltsync main.cc inputs.cc calibrate_command.cc sync_command.cc reconstruct_command.cc render_command.cc detect_command.cc stages.cc run_command.cc tags_command.cc import_command.cc)
target_link_libraries(dltsync PRIVATE dltsync_sync dltsync_io dltsync_synth dltsync_video dltsync_detect CLI11::CLI11)
target_include_directories(dltsync PRIVATE ${PROJECT_SOURCE_DIR})
