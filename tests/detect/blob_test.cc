// Blob markers: the assignment solver against brute force, and on rendered
// sphere markers (synth/) the blob detector's recall and centre accuracy,
// the tracker's identities through the movement, and names from a marker
// set; the object's AprilTag plates are not taken for blobs.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include "dltsync/detect/assignment.h"
#include "dltsync/detect/blob_detector.h"
#include "dltsync/detect/blob_tracker.h"
#include "dltsync/synth/renderer.h"

namespace dltsync {
namespace {

// The cheapest assignment of every row (rows <= cols) by trying every one.
double BruteForce(const Eigen::MatrixXd& cost) {
  std::vector<int> cols(cost.cols());
  std::iota(cols.begin(), cols.end(), 0);
  double best = 1e300;
  do {
    double sum = 0.0;
    for (int i = 0; i < cost.rows(); ++i) sum += cost(i, cols[i]);
    best = std::min(best, sum);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(MinCostAssignment, MatchesBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pick(0.0, 10.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int rows = 1 + trial % 5, cols = rows + trial % 3;
    Eigen::MatrixXd cost(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) cost(i, j) = pick(rng);
    const std::vector<int> a = MinCostAssignment(cost, 1e9);
    double sum = 0.0;
    std::vector<char> used(cols, 0);
    for (int i = 0; i < rows; ++i) {
      ASSERT_GE(a[i], 0);
      ASSERT_FALSE(used[a[i]]);
      used[a[i]] = 1;
      sum += cost(i, a[i]);
    }
    EXPECT_NEAR(sum, BruteForce(cost), 1e-9);
  }
}

TEST(MinCostAssignment, ForbiddenPairsAndSurplusRowsStayUnassigned) {
  Eigen::MatrixXd cost(3, 2);
  cost << 1, 100, 100, 100, 100, 2;  // row 1 may match nothing
  const std::vector<int> a = MinCostAssignment(cost, 100);
  EXPECT_EQ(a, (std::vector<int>{0, -1, 1}));
  EXPECT_EQ(MinCostAssignment(Eigen::MatrixXd(0, 3), 1).size(), 0u);
}

// Sphere markers on the body seen obliquely (left and right apart); with
// `object`, the pole frame's AprilTag plates too (which spheres pass in
// front of), else no calibration object.
SynthScene SphereScene(double noise, bool object) {
  nlohmann::json j = {{"seed", 4},
                      {"duration_s", 1.0},
                      {"movement", "giant_circle"},
                      {"background", "textured"},
                      {"body_markers", "spheres"},
                      {"sphere_radius_m", 0.035},
                      {"cameras",
                       {{{"size", {1280, 720}},
                         {"focal_px", 1400},
                         {"position", {-6, -6, 2.5}},
                         {"look_at", {0.3, 0, 2.7}},
                         {"fps", 50},
                         {"exposure_s", 0.002},
                         {"noise_sigma", noise}}}}};
  if (!object) j["object"] = {{"kind", "points"}, {"points", nlohmann::json::array()}};
  SynthScene scene;
  std::string error;
  EXPECT_TRUE(SceneFromJson(j, &scene, &error)) << error;
  return scene;
}

// Blobs matched to the visible landmarks (nearest within 2 px).
struct Match {
  int found = 0, visible = 0, spurious = 0;
  double sum_sq = 0.0;
};
Match MatchToTruth(const std::vector<Blob>& blobs, const Renderer::LandmarkTruth& truth) {
  Match m;
  std::vector<char> used(blobs.size(), 0);
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (!truth.visible[i]) continue;
    ++m.visible;
    int best = -1;
    double best_d = 2.0;
    for (size_t b = 0; b < blobs.size(); ++b) {
      const double d = (blobs[b].centre_px - truth.uv_px[i]).norm();
      if (d < best_d) best_d = d, best = static_cast<int>(b);
    }
    if (best < 0) continue;
    used[best] = 1;
    ++m.found;
    m.sum_sq += best_d * best_d;
  }
  for (char u : used) m.spurious += !u;
  return m;
}

TEST(BlobDetector, FindsTheSpheresAtSubPixelCentres) {
  const SynthScene scene = SphereScene(1.5, false);
  const Renderer renderer(scene, 0);
  Match all;
  int frames = 0;
  for (int k = 0; k < renderer.num_frames(); k += 5, ++frames) {
    GrayImage image;
    renderer.RenderFrame(k, &image);
    const Match m = MatchToTruth(DetectBlobs(image.view(), BlobOptions{}), renderer.Truth(renderer.Samples(k)[0]));
    all.found += m.found, all.visible += m.visible, all.spurious += m.spurious, all.sum_sq += m.sum_sq;
  }
  const double recall = static_cast<double>(all.found) / all.visible, rms = std::sqrt(all.sum_sq / all.found);
  std::printf("%d frames: recall %.3f (%d of %d), centre RMS %.4f px, %d blobs that are no landmark\n", frames, recall,
              all.found, all.visible, rms, all.spurious);
  // Spheres hidden behind others count as visible in the truth: recall
  // below 1 is occlusion, not misses.
  EXPECT_GT(recall, 0.9);
  EXPECT_LT(rms, 0.1);
  EXPECT_EQ(all.spurious, 0);
}

// The white cells and margins of AprilTag plates are square or framed, not
// round: with the pole frame in view, every blob is a sphere.
TEST(BlobDetector, TagPlatesAreNoBlobs) {
  const SynthScene scene = SphereScene(1.5, true);
  const Renderer renderer(scene, 0);
  int spurious = 0, found = 0;
  for (int k = 0; k < renderer.num_frames(); k += 10) {
    GrayImage image;
    renderer.RenderFrame(k, &image);
    const Match m = MatchToTruth(DetectBlobs(image.view(), BlobOptions{}), renderer.Truth(renderer.Samples(k)[0]));
    spurious += m.spurious, found += m.found;
  }
  EXPECT_GT(found, 30);
  EXPECT_EQ(spurious, 0);
}

TEST(BlobDetector, DarkBlobsOnLightGround) {
  // A dark disc of radius 6 px at (40.3, 30.7) on a grey level of 200.
  GrayImage image(80, 60, 200);
  const int n = 8;
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 80; ++u) {
      int inside = 0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const double du = u - 0.5 + (i + 0.5) / n - 40.3, dv = v - 0.5 + (j + 0.5) / n - 30.7;
          inside += du * du + dv * dv < 36.0;
        }
      image.pixels[v * 80 + u] = static_cast<std::uint8_t>(std::lround(200.0 - 150.0 * inside / (n * n)));
    }
  BlobOptions options;
  options.bright = false;
  const auto blobs = DetectBlobs(image.view(), options);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].centre_px.x(), 40.3, 0.02);
  EXPECT_NEAR(blobs[0].centre_px.y(), 30.7, 0.02);
  EXPECT_TRUE(DetectBlobs(image.view(), BlobOptions{}).empty());  // not bright
}

// Tracks over one second of giant circles: each track follows one landmark.
// names: when given, the first frame's true positions.
void TrackAndCheck(bool with_names) {
  const SynthScene scene = SphereScene(1.5, false);
  const Renderer renderer(scene, 0);
  BlobTrackerOptions options;
  const auto first = renderer.Truth(renderer.Samples(0)[0]);
  if (with_names)
    for (int i = 0; i < kNumLandmarks; ++i)
      if (first.visible[i]) options.names.push_back({LandmarkMarkerName(scene, i), first.uv_px[i]});
  BlobTracker tracker(options);
  std::map<std::string, std::map<int, int>> votes;  // track name -> landmark -> frames
  int observations = 0;
  int given_back = 0;
  // Each frame comes back late (first steps confirmed by the next frame).
  const auto vote = [&](const std::vector<BlobFrame>& frames) {
    for (const BlobFrame& f : frames) {
      EXPECT_EQ(f.serial, given_back++);
      const auto truth = renderer.Truth(renderer.Samples(f.serial)[0]);
      for (const TrackedBlob& t : f.blobs) {
        int nearest = -1;
        double best = 1.0;
        for (int i = 0; i < kNumLandmarks; ++i)
          if ((t.blob.centre_px - truth.uv_px[i]).norm() < best)
            best = (t.blob.centre_px - truth.uv_px[i]).norm(), nearest = i;
        ++votes[t.name][nearest];
        ++observations;
      }
    }
  };
  for (int k = 0; k < renderer.num_frames(); ++k) {
    GrayImage image;
    renderer.RenderFrame(k, &image);
    vote(tracker.Process(image.view(), renderer.Samples(k)[0].time_s));
  }
  vote(tracker.Finish());
  EXPECT_EQ(given_back, renderer.num_frames());
  int consistent = 0;
  for (const auto& [name, by_landmark] : votes) {
    int top = -2, top_n = 0;
    for (const auto& [landmark, n] : by_landmark)
      if (n > top_n) top = landmark, top_n = n;
    consistent += top_n;
    if (with_names) {
      EXPECT_GE(top, 0) << name;
      if (top >= 0) {
        EXPECT_EQ(name, LandmarkMarkerName(scene, top));
      }
    }
  }
  std::printf("%s: %zu tracks, %d observations, %.4f of them on their track's landmark\n",
              with_names ? "named from first-frame positions" : "named blob1, ...", votes.size(), observations,
              static_cast<double>(consistent) / observations);
  EXPECT_GT(static_cast<double>(consistent) / observations, 0.99);
  EXPECT_LE(static_cast<int>(votes.size()), with_names ? kNumLandmarks : 2 * kNumLandmarks);
  EXPECT_GT(observations, 40 * 10);
}

// Bright discs of radius 5 px on a dark 400 x 240 ground, at the given
// centres (the parts inside the image).
GrayImage Discs(const std::vector<Eigen::Vector2d>& centres) {
  GrayImage image(400, 240, 30);
  for (const Eigen::Vector2d& c : centres)
    for (int v = std::max(0, static_cast<int>(c.y()) - 7); v <= std::min(239, static_cast<int>(c.y()) + 7); ++v)
      for (int u = std::max(0, static_cast<int>(c.x()) - 7); u <= std::min(399, static_cast<int>(c.x()) + 7); ++u)
        if ((Eigen::Vector2d(u, v) - c).norm() < 5.0) image.pixels[v * 400 + u] = 220;
  return image;
}

// Marker a (named at (100, 100)) moves 30 px a frame and is hidden in
// frame 1, when an unnamed marker comes into view 12 px from a's last
// position and then moves down, not on from there. With no velocity yet, a
// takes that blob for its first step; no later frame confirms the step (a
// ends), so the observation is dropped, not written under a's name. Marker
// c, hidden in frame 2 only, has its first step confirmed when it comes
// back in frame 3. Every frame comes back once, in order.
TEST(BlobTracker, AFirstStepNoLaterFrameConfirmsIsDropped) {
  BlobTrackerOptions options;
  options.names = {{"a", Eigen::Vector2d(100, 100)}, {"c", Eigen::Vector2d(300, 60)}};
  BlobTracker tracker(options);
  const auto a = [](int k) { return Eigen::Vector2d(100 + 30 * k, 100); };
  const auto b = [](int k) { return Eigen::Vector2d(112, 100 + 12 * (k - 1)); };  // from frame 1
  const auto c = [](int k) { return Eigen::Vector2d(300 + 4 * k, 60); };
  std::vector<BlobFrame> frames;
  for (int k = 0; k < 10; ++k) {
    std::vector<Eigen::Vector2d> centres;
    if (k != 1) centres.push_back(a(k));
    if (k >= 1) centres.push_back(b(k));
    if (k != 2) centres.push_back(c(k));
    const GrayImage image = Discs(centres);
    for (BlobFrame& f : tracker.Process(image.view(), 0.02 * k)) frames.push_back(std::move(f));
  }
  for (BlobFrame& f : tracker.Finish()) frames.push_back(std::move(f));
  ASSERT_EQ(frames.size(), 10u);
  int a_rows = 0, c_rows = 0;
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(frames[k].serial, k);
    for (const TrackedBlob& t : frames[k].blobs) {
      if (t.name == "a") {
        ++a_rows;
        EXPECT_LT((t.blob.centre_px - a(k)).norm(), 0.5) << "frame " << k;
      }
      if (t.name == "c") {
        ++c_rows;
        EXPECT_LT((t.blob.centre_px - c(k)).norm(), 0.5) << "frame " << k;
      }
    }
  }
  EXPECT_EQ(a_rows, 1);  // frame 0 only: a is lost with its first step
  EXPECT_EQ(c_rows, 9);  // every frame but 2
}

TEST(BlobTracker, KeepsEachLandmarkUnderOneName) { TrackAndCheck(false); }
TEST(BlobTracker, NamesComeFromTheMarkerSet) { TrackAndCheck(true); }

}  // namespace
}  // namespace dltsync
