// Fuzzes the renderer's scene reader; an accepted scene is posed (the body
// and the cameras' truth at a few instants), not rendered.
#include "dltsync/io/json_file.h"
#include "dltsync/synth/scene.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dltsync::fuzz::WriteInput(data, size, ".json");
  nlohmann::json json;
  std::string error;
  if (!dltsync::ReadJsonFile(path, &json, &error)) return 0;
  dltsync::SynthScene scene;
  if (!dltsync::SceneFromJson(json, &scene, &error)) return 0;
  for (const dltsync::SynthCamera& camera : scene.cameras) {
    camera.TrueDlt();
    Eigen::Vector2d uv;
    for (const dltsync::ObjectTag& tag : scene.object) camera.Project(tag.centre, &uv);
  }
  return 0;
}
