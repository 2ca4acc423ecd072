# AprilTag families (libapriltag's code tables): what the detector decodes
# and the renderer and the tag sheets draw, below both.
# Debian's libapriltag splits the image helpers (image_u8_*) into apriltag-utils.
find_library(APRILTAG_LIBRARY apriltag REQUIRED)
find_library(APRILTAG_UTILS_LIBRARY apriltag-utils REQUIRED)
# The PDF tag sheets: cairo's PDF surface (Debian's libcairo2-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo-pdf)
add_library(dltsync_markers tag_family.cc tag_sheet.cc tag_sheet_pdf.cc)
target_link_libraries(dltsync_markers PUBLIC dltsync_core PRIVATE ${APRILTAG_LIBRARY} ${APRILTAG_UTILS_LIBRARY}
                      PkgConfig::CAIRO)
dltsync_publish_headers(dltsync_markers dltsync/markers)
