#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include "dltsync/detect/apriltag_detector.h"
#include "dltsync/detect/edge_refine.h"
#include "dltsync/synth/renderer.h"
#include "dltsync/video/video_reader.h"
#include "dltsync/video/video_writer.h"

namespace dltsync {
namespace {

namespace fs = std::filesystem;

SynthScene SmallScene() {
  nlohmann::json j = {{"seed", 5},
                      {"duration_s", 0.2},
                      {"movement", "giant_circle"},
                      {"background", "plain"},
                      {"body_tag_size_m", 0.3},
                      {"cameras",
                       {{{"size", {640, 360}},
                         {"focal_px", 480},
                         {"position", {-1, -7, 2}},
                         {"look_at", {0.3, 0, 2.7}},
                         {"fps", 50},
                         {"codec", "ffv1"},
                         {"noise_sigma", 1.0}},
                        {{"size", {640, 360}},
                         {"focal_px", 480},
                         {"position", {3, -7, 2}},
                         {"look_at", {0.3, 0, 2.7}},
                         {"fps", 59.94},
                         {"offset_s", 0.0123},
                         {"codec", "h264"},
                         {"scan", "tff"}}}}};
  SynthScene scene;
  std::string error;
  EXPECT_TRUE(SceneFromJson(j, &scene, &error)) << error;
  return scene;
}

TEST(SynthCamera, ProjectedTruthEqualsTheDltProjection) {
  const SynthScene scene = SmallScene();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> x(-3, 3), z(0, 5);
  for (const SynthCamera& cam : scene.cameras) {
    const Dlt dlt = cam.TrueDlt();
    for (int i = 0; i < 100; ++i) {
      const double pz = z(rng), py = x(rng) * 0.3, px = x(rng);  // in this order on every compiler
      const Eigen::Vector3d p(px, py, pz);
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.Project(p, &uv));
      EXPECT_LT((uv - dlt.Project(p)).norm(), 1e-9);
    }
  }
}

TEST(SynthCamera, UndistortInvertsTheDistortion) {
  SynthCamera cam;
  cam.k1 = -0.25;
  cam.k2 = 0.08;
  for (double u : {0.0, 200.0, 639.5, 1100.0, 1279.0})
    for (double v : {0.0, 359.5, 719.0}) {
      const Eigen::Vector2d xy = cam.Undistort({u, v});
      const double r2 = xy.squaredNorm(), d = 1 + cam.k1 * r2 + cam.k2 * r2 * r2;
      EXPECT_NEAR(cam.focal_px * xy.x() * d + cam.principal_point.x(), u, 1e-9);
      EXPECT_NEAR(cam.focal_px * xy.y() * d + cam.principal_point.y(), v, 1e-9);
    }
}

std::string RenderTo(const SynthScene& scene, int c, const fs::path& path, int frames) {
  const Renderer renderer(scene, c);
  const SynthCamera& cam = scene.cameras[c];
  VideoWriterOptions o;
  o.codec =
      cam.codec == SynthCamera::Codec::kFfv1 ? VideoWriterOptions::Codec::kFfv1 : VideoWriterOptions::Codec::kH264;
  o.width = cam.width;
  o.height = cam.height;
  o.fps_num = cam.fps_num;
  o.fps_den = cam.fps_den;
  o.scan = cam.scan == SynthCamera::Scan::kTopFieldFirst ? VideoWriterOptions::Scan::kTopFieldFirst
                                                         : VideoWriterOptions::Scan::kProgressive;
  VideoWriter writer;
  std::string error;
  EXPECT_TRUE(writer.Open(path.string(), o, &error)) << error;
  GrayImage image;
  for (int k = 0; k < frames; ++k) {
    renderer.RenderFrame(k, &image);
    EXPECT_TRUE(writer.Write(image.view(), &error)) << error;
  }
  EXPECT_TRUE(writer.Close(&error)) << error;
  return path.string();
}

TEST(Render, VideoDecodesToTheRightFramesAndTimestamps) {
  const SynthScene scene = SmallScene();
  const fs::path dir = fs::temp_directory_path() / "dltsync_render_test";
  fs::create_directories(dir);
  // 50 fps progressive FFV1 in MKV, and 59.94 fps interlaced (top field
  // first) H.264 in MP4: Matroska keeps timestamps to the millisecond only,
  // which would round 59.94 fps frame times by up to 0.5 ms.
  const std::string a = RenderTo(scene, 0, dir / "a.mkv", 8);
  const std::string b = RenderTo(scene, 1, dir / "b.mp4", 6);
  VideoReader reader;
  std::string error;
  ASSERT_TRUE(reader.Open(a, {}, &error)) << error;
  DecodedFrame f;
  int n = 0;
  while (reader.Next(&f)) {
    EXPECT_EQ(f.index, n);
    EXPECT_NEAR(f.time_s, n / 50.0, 1e-6);
    EXPECT_EQ(f.field_parity, -1);
    ++n;
  }
  EXPECT_EQ(n, 8);
  VideoReader fields;
  ASSERT_TRUE(fields.Open(b, {}, &error)) << error;
  n = 0;
  while (fields.Next(&f)) {
    EXPECT_NEAR(f.time_s, n * 0.5 * 1001.0 / 60000.0, 1e-6) << n;
    EXPECT_EQ(f.field_parity, n % 2);  // top field first
    EXPECT_EQ(f.gray.view.height, 180);
    ++n;
  }
  EXPECT_EQ(n, 12);
  EXPECT_TRUE(fields.stats().interlaced);

  // The ffmpeg command-line tool decodes both without error, and ffprobe
  // reads the same frame count and presentation times.
  for (const auto& [path, frames, period_s] :
       {std::tuple<std::string, int, double>{a, 8, 1.0 / 50}, {b, 6, 1001.0 / 60000}}) {
    EXPECT_EQ(
        std::system(("ffmpeg -v error -xerror -i " + path + " -f null - 2> " + (dir / "ffmpeg.txt").string()).c_str()),
        0)
        << path;
    const fs::path probe = dir / "probe.txt";
    ASSERT_EQ(std::system(("ffprobe -v error -select_streams v:0 -show_entries frame=pts_time -of csv=p=0 " + path +
                           " > " + probe.string())
                              .c_str()),
              0);
    std::ifstream in(probe);
    std::string line;
    int k = 0;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      EXPECT_NEAR(std::stod(line), k * period_s, 1e-3) << path << " frame " << k;  // Matroska: milliseconds
      ++k;
    }
    EXPECT_EQ(k, frames) << path;
  }
  fs::remove_all(dir);
}

TEST(Render, FfV1OutputIsBitIdenticalAcrossRuns) {
  const SynthScene scene = SmallScene();
  const fs::path dir = fs::temp_directory_path() / "dltsync_render_determinism";
  fs::create_directories(dir);
  const auto read_all = [](const std::string& path) {
    VideoReader r;
    std::string error;
    EXPECT_TRUE(r.Open(path, {}, &error)) << error;
    std::vector<std::uint8_t> bytes;
    DecodedFrame f;
    while (r.Next(&f))
      for (int v = 0; v < f.gray.view.height; ++v)
        for (int u = 0; u < f.gray.view.width; ++u) bytes.push_back(f.gray.view.at(u, v));
    return bytes;
  };
  const auto first = read_all(RenderTo(scene, 0, dir / "1.mkv", 4));
  const auto second = read_all(RenderTo(scene, 0, dir / "2.mkv", 4));
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first, second);
  fs::remove_all(dir);
}

// A clean render (no noise, no blur, lossless): libapriltag's centre lands
// on the true centre to about a tenth of a pixel, and the truth is visible.
TEST(Render, DetectedTagCentresMatchTheTruth) {
  SynthScene scene = SmallScene();
  scene.cameras[0].noise_sigma = 0.0;
  scene.cameras[0].focal_px = 560;  // tags of about 24 px, the whole circle in view
  scene.cameras[0].look_at = Eigen::Vector3d(0.3, 0, 2.8);
  const Renderer renderer(scene, 0);
  GrayImage image;
  renderer.RenderFrame(3, &image);
  AprilTagOptions options;
  options.quad_decimate = 1.0f;
  AprilTagDetector detector(options);
  const auto found = detector.Detect(image.view());
  const auto truth = renderer.Truth(renderer.Samples(3)[0]);
  int matched = 0;
  double sum_sq = 0.0;
  for (const TagDetection& d : found) {
    const int landmark = d.id - scene.body_first_id;
    if (landmark < 0 || landmark >= kNumLandmarks) continue;
    EXPECT_TRUE(truth.visible[landmark]);
    sum_sq += (d.centre_px - truth.uv_px[landmark]).squaredNorm();
    ++matched;
  }
  ASSERT_GE(matched, 3);  // the right-side plates hide the left ones in this view
  std::printf("%d plates of about 24 px: centre RMS %.4f px\n", matched, std::sqrt(sum_sq / matched));
  EXPECT_LT(std::sqrt(sum_sq / matched), 0.15);
}

// Sub-pixel exactness of the drawing itself: on large plates (about 65 px
// black-border edges), without noise, blur or a codec, each plate's outer
// edges are measured from the pixels by area coverage (detect/edge_refine.h),
// their intersections give its 4 corners, and the homography of the square
// onto those corners puts the centre at the intersection of the diagonals.
// That centre lies within 0.05 px of the true projected centre.
// (libapriltag's own homography centres scatter by 0.04-0.13 px on these
// images: its quad fit, not the drawing, limits them.)
TEST(Render, TagCentresLieWhereTheHomographyOfTheirDrawnEdgesPutsThem) {
  SynthScene scene = SmallScene();
  SynthCamera& cam = scene.cameras[0];
  cam.noise_sigma = 0.0;
  cam.width = 1280, cam.height = 720;
  cam.principal_point = {639.5, 359.5};
  cam.focal_px = 1500;
  cam.look_at = Eigen::Vector3d(0.3, 0, 2.8);
  const Renderer renderer(scene, 0);
  GrayImage image;
  renderer.RenderFrame(7, &image);
  AprilTagOptions options;
  options.quad_decimate = 1.0f;
  // libapriltag's corners (TagCentres::kHomography), only as the starting point
  AprilTagDetector detector(options);
  const auto found = detector.Detect(image.view());
  const auto truth = renderer.Truth(renderer.Samples(7)[0]);
  int measured = 0;
  double sum_sq = 0.0, worst = 0.0, detector_sum_sq = 0.0;
  for (const TagDetection& det : found) {
    const int landmark = det.id - scene.body_first_id;
    if (landmark < 0 || landmark >= kNumLandmarks || !truth.visible[landmark]) continue;
    EdgeRefineOptions strict;
    strict.max_line_rms_px = 0.05;  // noiseless: any scatter is an edge hidden by another plate
    SquareRefinement drawn;
    if (!RefineSquareByEdgeCoverage(image.view(), det.corners_px, 8, strict, &drawn)) continue;
    const double e = (drawn.centre_px - truth.uv_px[landmark]).norm();
    sum_sq += e * e, worst = std::max(worst, e);
    detector_sum_sq += (det.centre_px - truth.uv_px[landmark]).squaredNorm();
    ++measured;
  }
  ASSERT_GE(measured, 3);
  std::printf("%d plates: drawn centre RMS %.4f px (worst %.4f), libapriltag's centre RMS %.4f px\n", measured,
              std::sqrt(sum_sq / measured), worst, std::sqrt(detector_sum_sq / measured));
  EXPECT_LT(worst, 0.05);
}

// Plates face one way and are lost from a camera they turn away from, as
// real ones are. The four movements are planar and the plates face across
// that plane, so here a camera behind the plane stands for the turned-away
// view: its truth says no plate is visible though every centre is in the
// image, and the detector finds none of them, while the camera in front
// finds them (those not hidden by others).
TEST(Render, PlatesThatFaceAwayAreLost) {
  SynthScene scene = SmallScene();
  scene.cameras[0].noise_sigma = 0.0;
  scene.cameras[0].focal_px = 560;
  scene.cameras[0].look_at = Eigen::Vector3d(0.3, 0, 2.8);
  scene.cameras[1] = scene.cameras[0];
  scene.cameras[1].position = Eigen::Vector3d(1.0, 7.0, 2.0);  // behind the plane of the movement
  AprilTagOptions options;
  options.quad_decimate = 1.0f;
  AprilTagDetector detector(options);
  int visible[2] = {0, 0}, found[2] = {0, 0}, in_image[2] = {0, 0};
  for (int c = 0; c < 2; ++c) {
    const Renderer renderer(scene, c);
    for (int k = 0; k < renderer.num_frames(); k += 2) {
      GrayImage image;
      renderer.RenderFrame(k, &image);
      const auto truth = renderer.Truth(renderer.Samples(k)[0]);
      for (const TagDetection& d : detector.Detect(image.view())) {
        const int landmark = d.id - scene.body_first_id;
        if (landmark >= 0 && landmark < kNumLandmarks) ++found[c];
      }
      for (int i = 0; i < kNumLandmarks; ++i) {
        const Eigen::Vector2d& uv = truth.uv_px[i];
        in_image[c] += uv.x() >= 0 && uv.y() >= 0 && uv.x() < 640 && uv.y() < 360;
        visible[c] += truth.visible[i];
      }
    }
  }
  std::printf("in front: %d visible, %d found; behind: %d in the image, %d visible, %d found\n", visible[0], found[0],
              in_image[1], visible[1], found[1]);
  EXPECT_GT(found[0], 10);
  EXPECT_GT(in_image[1], 50);
  EXPECT_EQ(visible[1], 0);
  EXPECT_EQ(found[1], 0);
}

// Rolling shutter: each row is exposed at its own instant (line_time_s per
// row, from the frame's first row), so a fast plate is drawn where it was
// when its rows were read. The detected centres follow the rolling-shutter
// truth, and stand pixels away from where a global shutter would put them.
TEST(Render, RollingShutterRowsAreSeenAtTheirOwnInstants) {
  SynthScene scene = SmallScene();
  SynthCamera& camera = scene.cameras[0];
  camera.noise_sigma = 0.0;
  camera.focal_px = 560;
  camera.look_at = Eigen::Vector3d(0.3, 0, 2.8);
  camera.line_time_s = 40e-6;  // 14.4 ms from the top row to the bottom one
  const Renderer rolling(scene, 0);
  SynthScene global_scene = scene;
  global_scene.cameras[0].line_time_s = 0.0;
  const Renderer global(global_scene, 0);
  GrayImage image;
  rolling.RenderFrame(3, &image);
  AprilTagOptions options;
  options.quad_decimate = 1.0f;
  AprilTagDetector detector(options);
  const auto rolling_truth = rolling.Truth(rolling.Samples(3)[0]);
  const auto global_truth = global.Truth(global.Samples(3)[0]);
  int matched = 0;
  double to_rolling = 0.0, to_global = 0.0;
  for (const TagDetection& d : detector.Detect(image.view())) {
    const int landmark = d.id - scene.body_first_id;
    if (landmark < 0 || landmark >= kNumLandmarks) continue;
    to_rolling += (d.centre_px - rolling_truth.uv_px[landmark]).squaredNorm();
    to_global += (d.centre_px - global_truth.uv_px[landmark]).squaredNorm();
    ++matched;
  }
  ASSERT_GE(matched, 3);
  const double rms_rolling = std::sqrt(to_rolling / matched), rms_global = std::sqrt(to_global / matched);
  std::printf("detected centres: %.3f px RMS from the rolling-shutter truth, %.3f px from the global-shutter one\n",
              rms_rolling, rms_global);
  EXPECT_LT(rms_rolling, 0.25);
  EXPECT_GT(rms_global, 1.0);
}

}  // namespace
}  // namespace dltsync
