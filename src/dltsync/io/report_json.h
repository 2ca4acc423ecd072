// The sync report, JSON (interface.md, "Sync report"): the offsets, their
// intervals, the hyperbola, the candidates, the R curve, the verdict and the
// provenance (version, command line, inputs).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dltsync/core/sync_types.h"

namespace dltsync {

struct Provenance {
  std::string command;                                       // the command line as given
  std::vector<std::string> inputs;                           // input files
  std::vector<std::pair<std::string, std::string>> options;  // every option's value, defaults included
};

// A camera's coarse curve as the report stores it: whole up to
// kMaxStoredCurvePoints; a longer one (a long recording scanned over every
// offset it allows) keeps every point within kStoredCurveKeepFrames frame
// periods of a candidate (the hyperbola's neighbourhood) and elsewhere the
// lowest and highest point of each of kMaxStoredCurvePoints / 2 equal bins
// of offset, so that the plotted envelope and every minimum survive.
constexpr size_t kMaxStoredCurvePoints = 2000;
constexpr double kStoredCurveKeepFrames = 40.0;
std::vector<std::pair<double, double>> StoredCurve(const CameraSync& camera);

// The report as a JSON object (what report.html embeds), and as report.json's text.
nlohmann::json ReportJson(const SyncResult& result, const Provenance& provenance);
std::string FormatReportJson(const SyncResult& result, const Provenance& provenance);

// The per-camera clock mappings of a report, in its cameras' order, for
// reconstruction; *reference: index of the camera it names as "reference".
bool ReadReportMappings(const std::string& path, std::vector<ClockMapping>* mappings, int* reference,
                        std::string* error);

}  // namespace dltsync
