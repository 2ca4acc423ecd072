add_executable(dltsync main.cc inputs.cc calibrate_command.cc sync_command.cc reconstruct_command.cc)
target_link_libraries(dltsync PRIVATE dltsync_sync dltsync_io CLI11::CLI11)
target_include_directories(dltsync PRIVATE ${PROJECT_SOURCE_DIR})
