// Joint refinement of every camera's clock mapping (step 3 of the offset
// search): non-linear least squares (Ceres) over every camera's offset (and
// rate, with options.free_rate) and the 3D position of every reference
// point, the points being nuisance parameters that the Schur complement
// eliminates. Residuals: each point's distance from the reference's two
// normalised DLT planes (fixed) and from every other camera's, whose image
// position is its spline at t_cam = (t_ref - offset) / rate. The reference's
// mapping is held at (0, 1): that fixes the time origin and scale (gauge).
// A camera whose line time is free (SyncOptions::LineTimeFree) has it as one
// more unknown: its splines are of the instants at scene.line_time_s, and
// a change delta of the line time moves the spline time at which an
// instant t is seen to t - delta v(t) (v: the marker's row there), for the
// reference too (whose planes are then no longer fixed). maps[c].line_time_s
// comes in as the start and goes out as the optimum.
#pragma once

#include <string>
#include <vector>

#include "dltsync/sync/objective.h"
#include "dltsync/sync/offset_search.h"

namespace dltsync {

// From *maps (the pairwise estimates, one per camera: DLTSYNC_CHECK) to the joint optimum; false with
// *message when no point is shared or the solver fails. multiplicity (one
// per scene point, or null for all 1): how many times each point's residuals
// count, 0 leaving it out (a bootstrap replicate: bootstrap.h).
bool RefineJointly(const SyncScene& scene, const SyncOptions& options, std::vector<ClockMapping>* maps,
                   std::string* message, const std::vector<int>* multiplicity = nullptr);

}  // namespace dltsync
