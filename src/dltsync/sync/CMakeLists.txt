add_library(dltsync_sync offset_search.cc recording_clock.cc objective.cc camera_loader.cc coarse_scan.cc slice.cc bootstrap.cc joint_refinement.cc calibration_refinement.cc calibration_interval.cc hyperbola.cc line_fit.cc genlock.cc trajectories.cc drift.cc offset_bound.cc residual_noise.cc)
target_link_libraries(dltsync_sync PUBLIC dltsync_dlt dltsync_spline PRIVATE Ceres::ceres)
dltsync_publish_headers(dltsync_sync dltsync/sync)
