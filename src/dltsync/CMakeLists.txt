# Layers, bottom to top: core <- spline, dlt <- sync; io depends on core only.
# The link lists below are the layering: a target can include only what it links.
add_subdirectory(core)
add_subdirectory(spline)
add_subdirectory(dlt)
add_subdirectory(sync)
add_subdirectory(io)
add_subdirectory(video)
add_subdirectory(detect)
add_subdirectory(synth)
