// Fuzzes the OpenPose/Pose2Sim import: the input is one frame's keypoint
// JSON in a directory of its own.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "dltsync/io/interop.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("dltsync_fuzz_openpose_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "trial_000000000000_keypoints.json", std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  std::vector<dltsync::DigitisedRow> rows;
  std::string error;
  dltsync::ReadOpenPoseDirectory(dir.string(), 60.0, 0.3, dltsync::Body25bNames(), &rows, &error);
  return 0;
}
