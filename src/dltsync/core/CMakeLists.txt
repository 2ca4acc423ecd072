add_library(dltsync_core digitised.cc sync_types.cc camera_source.cc trajectory.cc)
target_include_directories(dltsync_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(dltsync_core PUBLIC Eigen3::Eigen)
