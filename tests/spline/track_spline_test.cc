#include "dltsync/spline/track_spline.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dltsync {
namespace {

TEST(TrackSpline, FitsEachRunAndNeverBridgesGaps) {
  Track track;
  track.marker = "tag3";
  for (int f = 0; f < 40; ++f) {
    if (f >= 15 && f < 20) continue;  // a gap of 5 frames
    if (f == 30) continue;            // and one of 1 frame
    const double t = f * 0.02;
    track.samples.push_back({.frame = f, .time_s = t, .u_px = 100 + 50 * t, .v_px = 200 - 30 * t * t});
  }
  const TrackSpline s = TrackSpline::Fit(track, {});
  ASSERT_EQ(s.runs().size(), 3u);
  double u, v;
  EXPECT_TRUE(s.Evaluate(0.1, &u, &v));
  EXPECT_NEAR(u, 105.0, 1e-6);
  EXPECT_FALSE(s.Evaluate(0.33, &u, &v));  // inside the 5-frame gap
  EXPECT_FALSE(s.Evaluate(0.59, &u, &v));  // inside the 1-frame gap
  EXPECT_FALSE(s.Evaluate(-0.001, &u, &v));
  EXPECT_FALSE(s.Evaluate(0.79, &u, &v));  // after the last sample
  EXPECT_TRUE(s.Evaluate(0.78, &u, &v));
  EXPECT_NEAR(v, 200 - 30 * 0.78 * 0.78, 1e-6);
}

TEST(TrackSpline, DropsRunsShorterThanTheMinimum) {
  Track track;
  for (int f : {0, 1, 2, 10, 11, 12, 13, 14, 15, 16})
    track.samples.push_back({.frame = f, .time_s = f / 50.0, .u_px = 1.0 * f, .v_px = 2.0 * f});
  const TrackSpline s = TrackSpline::Fit(track, {});
  ASSERT_EQ(s.runs().size(), 1u);
  double u, v;
  EXPECT_FALSE(s.Evaluate(0.02, &u, &v));
  EXPECT_TRUE(s.Evaluate(0.25, &u, &v));
}

}  // namespace
}  // namespace dltsync
