// Fuzzes the DLT CSV reader (11, 12 or 16 lines), then uses what it accepts.
#include "dltsync/io/dlt_csv.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dltsync::fuzz::WriteInput(data, size, ".csv");
  std::vector<dltsync::Dlt> dlts;
  std::string error;
  if (!dltsync::ReadDltCsv(path, &dlts, &error)) return 0;
  for (const dltsync::Dlt& dlt : dlts) {
    const Eigen::Vector2d uv = dlt.Project({0.1, 0.2, 0.3});
    dlt.Undistort(uv);
  }
  dltsync::FormatDltCsv(dlts);
  return 0;
}
