add_library(dltsync_dlt calibrate.cc reconstruct.cc camera_geometry.cc from_opencv_camera.cc)
target_link_libraries(dltsync_dlt PUBLIC dltsync_core PRIVATE Ceres::ceres)
dltsync_publish_headers(dltsync_dlt dltsync/dlt)
