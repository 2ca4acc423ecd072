add_library(dltsync_io json_file.cc text_table.cc uv_csv.cc dlt_csv.cc object_json.cc atomic_file.cc report_json.cc points_csv.cc c3d.cc html_report.cc interop.cc interrupt_cleanup.cc marker_positions.cc digitised_spool.cc trajectory_spool.cc camera_toml.cc)
# Camera models in TOML (Pose2Sim, caliscope): Debian's libtoml11-dev.
find_package(toml11 REQUIRED)
target_link_libraries(dltsync_io PUBLIC dltsync_core nlohmann_json::nlohmann_json PRIVATE toml11::toml11)
dltsync_publish_headers(dltsync_io dltsync/io)

# report.html's page (report_page/) and the libraries it draws with, Debian's
# libjs-three and libjs-chart.js, compiled into the binary so that every
# report is one self-contained file and the tool needs nothing at run time.
set(DLTSYNC_THREE_JS /usr/share/javascript/three/three.min.js)
set(DLTSYNC_CHART_JS /usr/share/javascript/chart.js/chart.min.js)
foreach(library ${DLTSYNC_THREE_JS} ${DLTSYNC_CHART_JS})
  if(NOT EXISTS ${library})
    message(FATAL_ERROR "${library} is missing: install libjs-three and libjs-chart.js (scripts/install-deps.sh)")
  endif()
endforeach()
set(page_dir ${CMAKE_CURRENT_SOURCE_DIR}/report_page)
set(page_files ${page_dir}/report.html ${page_dir}/report.css ${page_dir}/report.js ${DLTSYNC_THREE_JS} ${DLTSYNC_CHART_JS})
set(page_cc ${CMAKE_CURRENT_BINARY_DIR}/report_page_assets.cc)
string(JOIN "|" page_files_arg ${page_files})
add_custom_command(OUTPUT ${page_cc}
  COMMAND ${CMAKE_COMMAND} -DOUT=${page_cc} "-DNAMES=html|css|js|three|chart" "-DFILES=${page_files_arg}"
          -P ${page_dir}/embed.cmake
  DEPENDS ${page_files} ${page_dir}/embed.cmake
  COMMENT "Embedding report.html's page and libraries" VERBATIM)
target_sources(dltsync_io PRIVATE ${page_cc})
