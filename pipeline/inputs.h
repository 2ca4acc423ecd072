// The inputs that calibrate, sync, reconstruct and run read, opened and
// checked before any long work: digitised CSVs spooled into one
// DigitisedSpool (the one way every command reads digitised data), DLT
// files with their column count checked against the cameras, videos probed.
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/dlt_types.h"
#include "dltsync/io/digitised_spool.h"
#include "dltsync/io/uv_csv.h"

namespace dltsync {

// Camera i of *spool (named cam1, cam2, ...) from uv_paths[i]. One warning
// per file with duplicated markers goes to *warnings.
bool SpoolDigitisedCsvs(const std::vector<std::string>& uv_paths, const UvCsvOptions& options, DigitisedSpool* spool,
                        std::vector<std::string>* warnings, std::string* error);

// A warning for each camera of spool whose rows repeat a marker in a frame
// (left out of that frame, interface.md); `what` names the camera's source.
std::vector<std::string> RepeatedMarkerWarnings(const DigitisedSpool& spool, const std::vector<std::string>& what);

// A DLT CSV (io/dlt_csv.h), or a TOML file of OpenCV camera models
// (Pose2Sim's Calib.toml, caliscope's camera_array.toml: io/camera_toml.h)
// turned into DLTs (dlt/from_opencv_camera.h), one camera for each of
// expected_cameras, in order. dltdv_heights: empty for a file in dltsync's
// pixel convention; else the CSV is in DLTdv's (--dltdv) and these are the
// image heights, px (one for every camera, or one each). A camera whose
// distortion the DLT's terms follow less closely than kDistortionFitWarnPx
// RMS over the image gets a warning saying by how much.
constexpr double kDistortionFitWarnPx = 0.1;
bool LoadDlts(const std::string& path, size_t expected_cameras, const std::vector<double>& dltdv_heights,
              std::vector<Dlt>* dlts, std::vector<std::string>* warnings, std::string* error);

// Each media file opens and has a video stream (VideoReader::Open): a
// missing or unreadable video is reported before any frame is decoded.
bool ProbeMedia(const std::vector<std::string>& media, std::string* error);

// dir can take a run's outputs: it is a directory or can be made one, it is
// writable, and (unless replace) it holds no run yet (no report.json).
bool CheckOutputDirectory(const std::string& dir, bool replace, std::string* error);

}  // namespace dltsync
