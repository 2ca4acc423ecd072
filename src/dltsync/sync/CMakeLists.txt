add_library(dltsync_sync offset_search.cc hyperbola.cc genlock.cc trajectories.cc drift.cc offset_bound.cc)
target_link_libraries(dltsync_sync PUBLIC dltsync_dlt dltsync_spline PRIVATE Ceres::ceres)
dltsync_publish_headers(dltsync_sync dltsync/sync)
