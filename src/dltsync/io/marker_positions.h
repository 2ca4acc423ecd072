// First-frame marker positions (--blob-names; not to be confused with a
// marker set, --markers, which labels markers for TRC and C3D): each
// marker's name and where it is in a video's first frame, so the blob
// tracker can name what it follows (detect/blob_tracker.h):
//   {"markers": [{"name": "l_wrist", "uv": [u, v]}, ...]}
// u, v in pixels (OpenCV convention). Names are unique and non-empty.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace dltsync {

using MarkerPosition = std::pair<std::string, Eigen::Vector2d>;

// Errors name the file and what was expected.
bool ReadMarkerPositions(const std::string& path, std::vector<MarkerPosition>* markers, std::string* error);

}  // namespace dltsync
