// Fuzzes the sync report reader that reconstruct takes (--report).
#include "dltsync/io/report_json.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dltsync::fuzz::WriteInput(data, size, ".json");
  std::vector<dltsync::ClockMapping> mappings;
  int reference = 0;
  std::string error;
  dltsync::ReadReportMappings(path, &mappings, &reference, &error);
  return 0;
}
