// Fuzzes the JSON readers of user files: the calibration object, the marker
// set (labels) and the blob markers' first-frame positions.
#include <map>

#include "dltsync/io/marker_positions.h"
#include "dltsync/io/object_json.h"
#include "dltsync/io/points_csv.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dltsync::fuzz::WriteInput(data, size, ".json");
  dltsync::CalibrationObject object;
  std::string error;
  dltsync::ReadObjectJson(path, &object, &error);
  dltsync::MarkerSet markers;
  dltsync::ReadMarkerSet(path, &markers, &error);
  std::vector<dltsync::MarkerPosition> positions;
  dltsync::ReadMarkerPositions(path, &positions, &error);
  return 0;
}
