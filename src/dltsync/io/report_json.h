// The sync report, JSON (interface.md, "Sync report"): the offsets, their
// intervals, the hyperbola, the candidates, the R curve, the verdict and the
// provenance (version, command line, inputs).
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/sync_types.h"

namespace dltsync {

struct Provenance {
  std::string command;                                       // the command line as given
  std::vector<std::string> inputs;                           // input files
  std::vector<std::pair<std::string, std::string>> options;  // every option's value, defaults included
};

std::string FormatReportJson(const SyncResult& result, const Provenance& provenance);

// The per-camera mappings of a report, for reconstruction.
struct CameraMapping {
  std::string name;
  double offset_s = 0.0;
  double rate = 1.0;
};
// *reference: index of the camera the report names as "reference".
bool ReadReportMappings(const std::string& path, std::vector<CameraMapping>* mappings, int* reference,
                        std::string* error);

}  // namespace dltsync
