// Optimal one-to-one assignment (the linear assignment problem): rows to
// columns minimising the summed cost, by the Hungarian method with
// potentials (Kuhn 1955, Munkres 1957; O(rows^2 cols)). None of the
// project's dependencies offers it publicly (OpenCV keeps its own internal).
// Costs at or above `forbidden` mark pairs that may not be matched (beyond a
// tracker's gate): such rows come back unassigned.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace dltsync {

// For each row, its column, or -1 (more rows than columns, or only
// forbidden pairs left). Any shape; costs must be finite.
std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost, double forbidden);

}  // namespace dltsync
