// The 95% interval of a slice's vertex (slice.h) by a two-way bootstrap:
// blocks of reference frames (keeping the correlation between nearby frames
// and between the markers of one frame) crossed with markers (keeping each
// marker's own systematic error, such as a keypoint that means different
// things in different views), both drawn with replacement; each replicate's
// vertex from its own hyperbola fit. It measures the digitising noise, not
// the calibration's error.
#pragma once

#include "dltsync/sync/slice.h"

namespace dltsync {

// ci = [2.5%, 97.5%] quantiles of the replicates' vertices, s; replicates
// with no vertex inside the window count at its edges. False when more than
// 2.5% of them had none. options.bootstrap_replicates == 0: [t0, t0].
bool BootstrapInterval(const SyncScene& scene, const Slice& slice, const SyncOptions& options, double ci[2]);

}  // namespace dltsync
