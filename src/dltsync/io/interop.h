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

Dlt DltFromDltdv(const Dlt& dltdv, double height_px);
Dlt DltToDltdv(const Dlt& ours, double height_px);

// rows[c] gets camera c+1's rows; heights[c] its image height (one value
// serves every camera).
bool ReadXyptsCsv(const std::string& path, const std::vector<double>& heights, double fps,
                  std::vector<std::vector<DigitisedRow>>* rows, std::string* error);

// keypoint_names: names by index (BODY_25 when empty); missing names are kp<N>.
bool ReadOpenPoseDirectory(const std::string& dir, double fps, double min_confidence,
                           const std::vector<std::string>& keypoint_names, std::vector<DigitisedRow>* rows,
                           std::string* error);

const std::vector<std::string>& Body25Names();
const std::vector<std::string>& Body25bNames();  // OpenPose's BODY_25B, as Pose2Sim uses

}  // namespace dltsync
