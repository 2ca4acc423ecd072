// dltsync render SCENE.json --out DIR
// Renders every camera of a synthetic scene to DIR/cam<N>.mp4 (H.264) or
// .mkv (FFV1), with DIR/object.json (interface.md) and DIR/truth.json.
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include "pipeline/cli/commands.h"
#include "pipeline/cli/options.h"
#include "pipeline/render.h"

namespace dltsync {
namespace {

struct RenderArgs {
  std::string scene_path;
  std::string out_dir;
  int max_frames = 0;
  bool force = false;
};

int RunRender(const RenderArgs& args) {
  const bool tty = isatty(STDERR_FILENO);
  // On a terminal a line redrawn; off one, a line a camera (a log shows the
  // long work going on).
  const RenderProgress progress = [tty](const std::string& camera, int done, int frames) {
    if (tty)
      std::fprintf(stderr, "\r%s: frame %d/%d%s", camera.c_str(), done, frames, done == frames ? "\n" : "");
    else if (done == 0)
      std::fprintf(stderr, "%s: rendering %d frames\n", camera.c_str(), frames);
  };
  int cameras = 0;
  std::string error;
  if (!RenderScene(args.scene_path, {args.out_dir, args.max_frames, args.force}, progress, &cameras, &error))
    return Fail("render", error, kExitFailed);
  std::cout << "rendered " << cameras << " cameras to " << args.out_dir << "\n";
  return kExitOk;
}

}  // namespace

CommandRunner AddRenderCommand(CLI::App* app) {
  auto args = std::make_shared<RenderArgs>();
  app->add_option("scene", args->scene_path, "scene JSON (sample_videos/README.md)")->required();
  app->add_option("--out", args->out_dir, "directory for cam<N>.mp4|.mkv, object.json, truth.json")->required();
  app->add_option("--frames", args->max_frames, "render at most this many frames per camera (0: the whole duration)")
      ->check(kNonNegative);
  app->add_flag("--force", args->force, "replace a rendering already in --out");
  return [args] { return RunRender(*args); };
}

}  // namespace dltsync
