// `render` as a library call: every camera of a synthetic scene (synth/)
// rendered to out_dir/cam<N>.mp4 (H.264) or .mkv (FFV1), two frames at a
// time on the two cores, with out_dir/object.json (interface.md) and
// out_dir/truth.json: per camera its name, fps, offset_s, rate, the true DLT
// "L", "size", lens and scan, the object's image positions, and per frame
// (or field) every landmark's true 3D and image position. The videos are
// written to temporaries and moved into place at the end; a failure or an
// interrupt leaves nothing (and removes out_dir if it made it).
#pragma once

#include <functional>
#include <string>

namespace dltsync {

struct RenderOptions {
  std::string out_dir;
  int max_frames = 0;  // per camera; 0: the scene's whole duration
  bool force = false;  // replace a rendering already in out_dir
};

// progress(camera, frames_done, frames): at each camera's start and as it goes.
using RenderProgress = std::function<void(const std::string& camera, int frames_done, int frames)>;

// *cameras: how many were rendered.
bool RenderScene(const std::string& scene_path, const RenderOptions& options, const RenderProgress& progress,
                 int* cameras, std::string* error);

}  // namespace dltsync
