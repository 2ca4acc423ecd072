# Debian's libapriltag splits the image helpers (image_u8_*) into apriltag-utils.
find_library(APRILTAG_LIBRARY apriltag REQUIRED)
find_library(APRILTAG_UTILS_LIBRARY apriltag-utils REQUIRED)
add_library(dltsync_detect tag_family.cc apriltag_detector.cc tag_tracker.cc)
target_link_libraries(dltsync_detect PUBLIC dltsync_core PRIVATE ${APRILTAG_LIBRARY} ${APRILTAG_UTILS_LIBRARY})
