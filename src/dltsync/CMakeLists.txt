# Layers, bottom to top (design.md, "Layout"): core <- spline, dlt <- sync <- synth;
# markers, video, detect and io on core; detect and synth on markers.
# Each target publishes only its own folder's headers, as dltsync/FOLDER/...,
# through a directory of the build tree that holds nothing else: a target
# sees only the headers of what it links, so the link lists below are the
# layering, and an include across it does not compile.
# (scripts/check-layers.sh checks the same table and names the line;
# dltsync_publish_headers is in the top CMakeLists.txt.)

add_subdirectory(core)
add_subdirectory(markers)
add_subdirectory(spline)
add_subdirectory(dlt)
add_subdirectory(sync)
add_subdirectory(io)
add_subdirectory(video)
add_subdirectory(detect)
add_subdirectory(synth)
