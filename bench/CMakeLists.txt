add_executable(sync_bench sync_bench.cc)
target_link_libraries(sync_bench PRIVATE dltsync_sync benchmark::benchmark)
target_include_directories(sync_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
