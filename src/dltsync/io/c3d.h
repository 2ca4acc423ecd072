// C3D output (the biomechanics standard, c3d.org "The C3D File Format User
// Guide"): a 512-byte header block, a parameter section (groups POINT and
// ANALOG: POINT:USED, SCALE < 0 meaning float data, RATE, DATA_START,
// FRAMES, LABELS, DESCRIPTIONS, UNITS), then per frame, per point, 4 floats:
// x, y, z and a residual word (0 valid, -1 missing). Little-endian (Intel
// processor type), one frame per distinct reference time, 1-based frames.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dltsync/core/trajectory.h"
#include "dltsync/io/text_sink.h"

namespace dltsync {

// labels: marker name -> label (markers without one keep their name).
// The bytes go to sink in pieces (text_sink.h; CollectInto for a string).
bool WriteC3d(const TrajectorySequence& samples, double frame_rate_hz, const std::string& units,
              const std::map<std::string, std::string>& labels, const TextSink& sink, std::string* error);

}  // namespace dltsync
