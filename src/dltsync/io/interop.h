// Data from other tools.
//
// DLTdv and Argus (Hedrick 2008; Jackson et al. 2016) put the image origin at
// the bottom-left with y up and count pixels from 1 as MATLAB does, so their
// (x, y) is taken here to be (u + 1, H - v) for an image H pixels high, in
// dltsync's convention (u right, v down, (0,0) the centre of the top-left
// pixel). Their DLT files look like ours (11 lines, a column per camera), so
// converting them needs each camera's image height, given explicitly.
//
// xypts CSV (DLTdv/Argus digitised points): a header "<track>_cam<N>_X,
// <track>_cam<N>_Y, ..." and one row per frame, NaN where not digitised. The
// file carries no times: frame k is at k / fps.
//
// OpenPose JSON keypoints (also what Pose2Sim reads): one file per frame,
// "<name>_<frame>_keypoints.json" with people[i].pose_keypoints_2d = [x, y,
// confidence, ...]; (x, y) are pixel coordinates with (0,0) at the top-left
// pixel's centre, as ours. The most confident person of each frame is kept;
// keypoints with confidence below min_confidence (or 0) are left out, and
// each one's confidence (at most 1) is its row's weight.
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/digitised.h"
#include "dltsync/core/dlt_types.h"

namespace dltsync {

// The image coordinates a tool writes, (x, y) = (u + x_shift, y_sign v + y_origin)
// for our (u, v) (the top-left pixel's centre at (0, 0), v down), as read
// in each tool's source (docs/formats.md, "DLTdv / Argus"):
//   DLTdv 5-7 (kDltdv7): frames flipped upside down and shown in MATLAB's
//     1-based pixel centres: x = u + 1, y = H - v;
//   DLTdv8 (kDltdv8): frames as decoded, MATLAB's image axes: x = u + 1,
//     y = v + 1;
//   Argus (kArgus): y up from the bottom, x as the image's column, as
//     Argus's own DeepLabCut converter writes them: x = u, y = H - v.
enum class XyptsConvention { kDltdv7, kDltdv8, kArgus };
struct PixelConvention {
  double x_shift = 0.0;
  double y_sign = 1.0;
  double y_origin = 0.0;
};
// height_px: the image's, needed where y is measured up (kDltdv7, kArgus).
PixelConvention ConventionOf(XyptsConvention tool, double height_px);
bool NeedsHeight(XyptsConvention tool);
// "dltdv7", "dltdv8", "argus"; false for any other name.
bool ParseXyptsConvention(const std::string& name, XyptsConvention* tool);

// A DLT in a tool's coordinates from ours, and back (the numerators take the
// shift and the flip; of the distortion terms, only L16 changes sign, when y
// is flipped). DltFromDltdv and DltToDltdv: DLTdv 5-7's (--dltdv).
Dlt DltFromPixelConvention(const Dlt& theirs, const PixelConvention& convention);
Dlt DltToPixelConvention(const Dlt& ours, const PixelConvention& convention);
Dlt DltFromDltdv(const Dlt& dltdv, double height_px);
Dlt DltToDltdv(const Dlt& ours, double height_px);

// rows[c] gets camera c+1's rows; heights[c] its image height (one value
// serves every camera; none for kDltdv8). Columns <track>_cam<N>_X/_Y
// (DLTdv) or <track>_cam_<N>_x/_y (Argus), in any order.
bool ReadXyptsCsv(const std::string& path, XyptsConvention tool, const std::vector<double>& heights, double fps,
                  std::vector<std::vector<DigitisedRow>>* rows, std::string* error);

// The xypts CSV of cameras[c] (camera c+1) in the layout DLTdv's code fills
// (point-major: pt1_cam1_X, pt1_cam1_Y, pt1_cam2_X, ...; a row per frame
// from frame 0, NaN where a camera did not see the point), the points named
// by their markers; Argus's column names for kArgus.
std::string FormatXyptsCsv(const std::vector<std::vector<DigitisedRow>>& cameras, XyptsConvention tool,
                           const std::vector<double>& heights);

// keypoint_names: names by index (BODY_25 when empty); missing names are kp<N>.
bool ReadOpenPoseDirectory(const std::string& dir, double fps, double min_confidence,
                           const std::vector<std::string>& keypoint_names, std::vector<DigitisedRow>* rows,
                           std::string* error);

const std::vector<std::string>& Body25Names();
const std::vector<std::string>& Body25bNames();  // OpenPose's BODY_25B, as Pose2Sim uses

}  // namespace dltsync
