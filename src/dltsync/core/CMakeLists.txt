add_library(dltsync_core digitised.cc sync_types.cc camera_source.cc rolling_shutter.cc trajectory.cc)
target_link_libraries(dltsync_core PUBLIC Eigen3::Eigen)
dltsync_publish_headers(dltsync_core dltsync/core)
