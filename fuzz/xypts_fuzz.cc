// Fuzzes the DLTdv/Argus xypts import.
#include "dltsync/io/interop.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dltsync::fuzz::WriteInput(data, size, ".csv");
  std::vector<std::vector<dltsync::DigitisedRow>> rows;
  std::string error;
  dltsync::ReadXyptsCsv(path, dltsync::XyptsConvention::kDltdv7, {720.0}, 50.0, &rows, &error);
  return 0;
}
