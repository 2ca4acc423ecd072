// Loading the command-line inputs shared by calibrate, sync and reconstruct,
// with the warnings a user should see (duplicated markers left out).
#pragma once

#include <CLI/CLI.hpp>
#include <limits>
#include <string>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/core/dlt_types.h"
#include "dltsync/io/uv_csv.h"
#include "dltsync/video/video_reader.h"

namespace dltsync {

// Reads each UV CSV into a CameraData named cam1, cam2, ... Prints a warning
// line to stderr for each file with duplicated markers.
bool LoadCameras(const std::vector<std::string>& uv_paths, const UvCsvOptions& options,
                 std::vector<CameraData>* cameras, std::string* error);

// dltdv_heights: empty for a file in dltsync's pixel convention; else the
// file is in DLTdv's (--dltdv) and these are the image heights, px (one for
// every camera, or one each).
bool LoadDlts(const std::string& path, size_t expected_cameras, std::vector<Dlt>* dlts, std::string* error,
              const std::vector<double>& dltdv_heights = {});

// "1080" or "1080,720" -> heights; false on anything else.
bool ParseHeights(const std::string& text, std::vector<double>* heights);

// The options sync, run and check-genlock share (interface.md: "run and
// check-genlock take sync's options"), on one app.
struct SyncCliOptions {
  double max_offset_s = std::numeric_limits<double>::infinity();
  std::string rate = "fixed";
  double tolerance_s = 0.0005;
  int reference = 1;  // 1-based
  double span_s = 60.0;  // SyncOptions::sync_span_s
};
void AddSyncCliOptions(CLI::App* app, SyncCliOptions* options);

// --model 11|12|16|auto: the DLT that calibrate, run and check-genlock fit
// (auto: for each camera the one whose held-out error is lowest, see
// RecommendDltModel). Stored as the parameter count, 0 for auto.
void AddDltModelOption(CLI::App* app, int* parameters);

// --tag-centres coverage|homography: how AprilTag centres are measured
// (AprilTagOptions::refine_by_coverage; homography, libapriltag's, is the
// default).
void AddTagCentresOption(CLI::App* app, bool* refine_by_coverage);

// --fields auto|off|tff|bff (CLI11 has checked the word).
VideoReaderOptions::Fields ParseFields(const std::string& word);

// "A:B" -> [A, B], both included, A <= B, both >= 0.
bool ParseFrameRange(const std::string& text, int* first, int* last);

}  // namespace dltsync
