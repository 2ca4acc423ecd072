# Debian's libapriltag splits the image helpers (image_u8_*) into apriltag-utils.
find_library(APRILTAG_LIBRARY apriltag REQUIRED)
find_library(APRILTAG_UTILS_LIBRARY apriltag-utils REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc aruco)
add_library(dltsync_detect apriltag_detector.cc changed_area.cc edge_refine.cc tag_model_fit.cc tag_remeasure.cc tag_tracker.cc plate_overlap.cc assignment.cc blob_detector.cc
            blob_tracker.cc charuco_detector.cc)
target_link_libraries(dltsync_detect PUBLIC dltsync_core dltsync_markers PRIVATE ${APRILTAG_LIBRARY}
                      ${APRILTAG_UTILS_LIBRARY} opencv_core opencv_imgproc opencv_aruco)
target_include_directories(dltsync_detect PRIVATE ${OpenCV_INCLUDE_DIRS})
dltsync_publish_headers(dltsync_detect dltsync/detect)
