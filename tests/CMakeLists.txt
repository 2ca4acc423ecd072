include(GoogleTest)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d aruco)

# dltsync_test(NAME SOURCES... LIBS libs...): one GoogleTest binary, its tests
# registered with CTest one by one.
function(dltsync_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    DLTSYNC_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    DLTSYNC_BINARY="$<TARGET_FILE:dltsync>")
  target_include_directories(${name} PRIVATE ${OpenCV_INCLUDE_DIRS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

dltsync_test(spline_test SOURCES spline/quintic_spline_test.cc spline/track_spline_test.cc LIBS dltsync_spline)
dltsync_test(sync_test SOURCES sync/stages_test.cc sync/offset_search_test.cc sync/drift_test.cc sync/distortion_sync_test.cc sync/offset_bound_test.cc sync/trajectories_test.cc sync/calibration_test.cc sync/rolling_shutter_test.cc LIBS dltsync_sync dltsync_synth)
dltsync_test(dlt_test SOURCES dlt/calibrate_test.cc dlt/distortion_test.cc dlt/camera_geometry_test.cc
             dlt/from_opencv_camera_test.cc LIBS dltsync_dlt dltsync_io dltsync_synth opencv_core opencv_calib3d)
dltsync_test(realdata_test SOURCES e2e/realdata_test.cc e2e/caliscope_distortion_test.cc
             LIBS dltsync_sync dltsync_io dltsync_pipeline opencv_core opencv_calib3d nlohmann_json::nlohmann_json)
dltsync_test(cli_test SOURCES e2e/cli_test.cc LIBS dltsync_io dltsync_synth nlohmann_json::nlohmann_json)
add_dependencies(cli_test dltsync)
dltsync_test(core_test SOURCES core/digitised_test.cc core/parallel_test.cc LIBS dltsync_core)
dltsync_test(detect_test SOURCES detect/apriltag_photos_test.cc detect/changed_area_test.cc detect/charuco_test.cc
             detect/tag_tracker_test.cc
             detect/tag_remeasure_test.cc
             detect/tag_model_fit_test.cc
             detect/tag_homography_test.cc
             detect/plate_overlap_test.cc
             LIBS dltsync_detect dltsync_video opencv_core opencv_imgproc opencv_aruco)
dltsync_test(synth_test SOURCES synth/render_test.cc LIBS dltsync_synth dltsync_video dltsync_detect)
dltsync_test(video_pipeline_test SOURCES e2e/video_pipeline_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(video_pipeline_test dltsync)
dltsync_test(report_page_test SOURCES e2e/report_page_test.cc LIBS dltsync_io)
dltsync_test(session_workflow_test SOURCES e2e/session_workflow_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(session_workflow_test dltsync)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Workflow.SummaryPatterns COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/workflow/summarise_test.py)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
dltsync_test(video_test SOURCES video/video_reader_test.cc video/frame_pool_test.cc
             LIBS dltsync_video PkgConfig::TEST_LIBAV)
dltsync_test(io_test SOURCES io/report_json_test.cc io/c3d_test.cc io/interop_test.cc io/atomic_file_test.cc io/spool_test.cc LIBS dltsync_io)
dltsync_test(bad_input_test SOURCES e2e/bad_input_test.cc)
add_dependencies(bad_input_test dltsync)
dltsync_test(blob_test SOURCES detect/blob_test.cc LIBS dltsync_detect dltsync_synth)
dltsync_test(pipeline_test SOURCES pipeline/stages_test.cc LIBS dltsync_pipeline dltsync_synth)
target_compile_definitions(pipeline_test PRIVATE DLTSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The tree as its .clang-format writes it, and no layer including a higher one.
add_test(NAME Format.TreeIsClangFormatted COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
add_test(NAME Layers.NoLayerIncludesAHigherOne COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layers.sh)
