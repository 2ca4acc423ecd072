add_library(dltsync_synth scene.cc body.cc renderer.cc)
target_link_libraries(dltsync_synth PUBLIC dltsync_sync dltsync_detect nlohmann_json::nlohmann_json)
