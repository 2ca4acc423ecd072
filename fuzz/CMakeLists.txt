# libFuzzer targets, one per parser of user input (clang only):
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DDLTSYNC_FUZZ=ON
# scripts/fuzz.sh runs them for a while, or replays their corpora (CI).
function(dltsync_fuzzer name)
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_link_libraries(${name}_fuzz PRIVATE ${ARGN})
  target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
endfunction()

dltsync_fuzzer(uv_csv dltsync_io)
dltsync_fuzzer(dlt_csv dltsync_io)
dltsync_fuzzer(object_json dltsync_io)
dltsync_fuzzer(report_json dltsync_io)
dltsync_fuzzer(xypts dltsync_io)
dltsync_fuzzer(openpose dltsync_io)
dltsync_fuzzer(scene_json dltsync_synth dltsync_io)
dltsync_fuzzer(video dltsync_video)
dltsync_fuzzer(tag_model dltsync_detect)
