add_library(dltsync_io json_file.cc text_table.cc uv_csv.cc dlt_csv.cc object_json.cc atomic_file.cc report_json.cc points_csv.cc c3d.cc html_report.cc interop.cc interrupt_cleanup.cc marker_positions.cc digitised_spool.cc trajectory_spool.cc camera_toml.cc)
# Camera models in TOML (Pose2Sim, caliscope): Debian's libtoml11-dev.
find_package(toml11 REQUIRED)
target_link_libraries(dltsync_io PUBLIC dltsync_core nlohmann_json::nlohmann_json PRIVATE toml11::toml11)
dltsync_publish_headers(dltsync_io dltsync/io)
