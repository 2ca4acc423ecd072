add_library(dltsync_synth scene.cc body.cc renderer.cc)
target_link_libraries(dltsync_synth PUBLIC dltsync_sync dltsync_markers nlohmann_json::nlohmann_json)
dltsync_publish_headers(dltsync_synth dltsync/synth)
