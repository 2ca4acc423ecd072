// Fuzzes the digitised CSV reader and what every command builds from it.
#include "dltsync/io/uv_csv.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dltsync::fuzz::WriteInput(data, size, ".csv");
  std::vector<dltsync::DigitisedRow> rows;
  std::string error;
  if (!dltsync::ReadUvCsv(path, {}, &rows, &error)) return 0;
  dltsync::CameraData camera;
  dltsync::DigitisedIssues issues;
  dltsync::BuildCameraData("cam1", rows, &camera, &issues, &error);
  return 0;
}
