# The pipeline's stages as a library (Digitise, CalibrateCameras, Synchronise,
# Reconstruct, WriteRunOutputs; run.h wires them for run and check-genlock),
# Render (render.h), and in cli/ the dltsync command line that parses, calls them and prints.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
add_library(dltsync_pipeline digitise.cc overlay.cc calibrate.cc synchronise.cc reconstruct.cc inputs.cc run.cc render.cc
            outputs.cc)
target_link_libraries(dltsync_pipeline PUBLIC dltsync_sync dltsync_io dltsync_video dltsync_detect dltsync_synth
                      PRIVATE opencv_core opencv_imgproc)
target_include_directories(dltsync_pipeline PRIVATE ${OpenCV_INCLUDE_DIRS})
dltsync_publish_headers(dltsync_pipeline pipeline)
add_subdirectory(cli)
