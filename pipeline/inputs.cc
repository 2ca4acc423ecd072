#include "pipeline/inputs.h"

#include <iostream>
#include <sstream>

#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/interop.h"
#include "dltsync/io/text_table.h"

namespace dltsync {

bool LoadCameras(const std::vector<std::string>& uv_paths, const UvCsvOptions& options,
                 std::vector<CameraData>* cameras, std::string* error) {
  cameras->clear();
  for (size_t i = 0; i < uv_paths.size(); ++i) {
    std::vector<DigitisedRow> rows;
    if (!ReadUvCsv(uv_paths[i], options, &rows, error)) return false;
    CameraData cam;
    DigitisedIssues issues;
    if (!BuildCameraData("cam" + std::to_string(i + 1), rows, &cam, &issues, error)) {
      *error = uv_paths[i] + ": " + *error;
      return false;
    }
    if (!issues.duplicates.empty())
      std::cerr << "warning: " << uv_paths[i] << ": " << issues.duplicates.size()
                << " (marker, frame) pairs have several rows (first: " << issues.duplicates.front().first
                << " in frame " << issues.duplicates.front().second << "); left out of those frames\n";
    cameras->push_back(std::move(cam));
  }
  return true;
}

bool LoadDlts(const std::string& path, size_t expected_cameras, std::vector<Dlt>* dlts, std::string* error,
              const std::vector<double>& dltdv_heights) {
  if (!ReadDltCsv(path, dlts, error)) return false;
  if (dlts->size() != expected_cameras) {
    *error = path + ": holds " + std::to_string(dlts->size()) + " camera columns but " +
             std::to_string(expected_cameras) + " cameras were given";
    return false;
  }
  if (!dltdv_heights.empty()) {
    if (dltdv_heights.size() != 1 && dltdv_heights.size() != dlts->size()) {
      *error = "--dltdv: give one image height, or one per camera (" + std::to_string(dlts->size()) + ")";
      return false;
    }
    for (size_t c = 0; c < dlts->size(); ++c)
      (*dlts)[c] = DltFromDltdv((*dlts)[c], dltdv_heights.size() == 1 ? dltdv_heights[0] : dltdv_heights[c]);
  }
  return true;
}

bool ParseHeights(const std::string& text, std::vector<double>* heights) {
  heights->clear();
  std::stringstream ss(text);
  std::string field;
  while (std::getline(ss, field, ',')) {
    double h;
    if (!ParseFiniteDouble(field, &h) || h <= 0) return false;
    heights->push_back(h);
  }
  return !heights->empty();
}

void AddSyncCliOptions(CLI::App* app, SyncCliOptions* o) {
  app->add_option(
         "--max-offset", o->max_offset_s,
         "bound on |offset| of every camera, s (default: all offsets with half of the shorter recording overlapping)")
      ->check(CLI::PositiveNumber);
  app->add_option("--rate", o->rate, "fixed: clocks run at the same rate; free: estimate each camera's rate")
      ->check(CLI::IsMember({"fixed", "free"}))
      ->default_val("fixed");
  app->add_option("--tolerance", o->tolerance_s, "genlock tolerance, s")
      ->check(CLI::NonNegativeNumber)
      ->default_val(0.0005);
  app->add_option("--reference", o->reference, "reference camera, 1-based")->default_val(1);
  app->add_option("--sync-span", o->span_s,
                  "s of the reference recording the sync looks at: a longer one in 6 windows spread over it, so "
                  "that memory does not grow with the recording")
      ->check(CLI::PositiveNumber)
      ->default_val(60);
}

void AddDltModelOption(CLI::App* app, int* parameters) {
  app->add_option_function<std::string>(
         "--model", [parameters](const std::string& word) { *parameters = word == "auto" ? 0 : std::stoi(word); },
         "DLT model: 11, 12 (one radial distortion term), 16 (three radial, two decentering), or auto (per camera, "
         "the one that predicts held-out control points best)")
      ->check(CLI::IsMember({"11", "12", "16", "auto"}))
      ->type_name("11|12|16|auto")
      ->default_str("11");
}

void AddTagCentresOption(CLI::App* app, bool* refine_by_coverage) {
  app->add_option_function<std::string>(
         "--tag-centres", [refine_by_coverage](const std::string& word) { *refine_by_coverage = word == "coverage"; },
         "homography: libapriltag's own quad fit; coverage: each tag's corners and centre then refined from its "
         "black border's edges by area coverage (better for large, sharp tags, 40 px and more; worse for small, "
         "compressed ones)")
      ->check(CLI::IsMember({"coverage", "homography"}))
      ->type_name("coverage|homography")
      ->default_str("homography");
}

VideoReaderOptions::Fields ParseFields(const std::string& word) {
  if (word == "off") return VideoReaderOptions::Fields::kOff;
  if (word == "tff") return VideoReaderOptions::Fields::kTopFirst;
  if (word == "bff") return VideoReaderOptions::Fields::kBottomFirst;
  return VideoReaderOptions::Fields::kAuto;
}

bool ParseFrameRange(const std::string& text, int* first, int* last) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return false;
  return ParseInt(text.substr(0, colon), first) && ParseInt(text.substr(colon + 1), last) && *first >= 0 &&
         *first <= *last;
}

}  // namespace dltsync
