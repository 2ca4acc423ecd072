// What run keeps on disk while it goes on: the digitised rows, read back by
// time (io/digitised_spool.h), and the 3D samples, read back by the writers
// (io/trajectory_spool.h). Both must give back exactly what went in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dltsync/io/c3d.h"
#include "dltsync/io/digitised_spool.h"
#include "dltsync/io/points_csv.h"
#include "dltsync/io/trajectory_spool.h"
#include "dltsync/io/uv_csv.h"

namespace dltsync {
namespace {

constexpr char kHeader[] = "frame,time_s,marker,u,v,decision_margin,hamming\n";

// 500 frames at 50 fps from t = 0.1 s: "a" in every frame, "b" in frames
// 100-399; times with nine decimals and u, v with four, as the CSV holds them.
std::vector<DigitisedRow> Rows() {
  std::vector<DigitisedRow> rows;
  for (int f = 0; f < 500; ++f) {
    const double t = std::round(1e9 * (0.1 + 0.02 * f)) / 1e9;  // as the CSV holds it
    rows.push_back({f, t, "a", std::round(1e4 * (100 + 3 * std::sin(t))) / 1e4, 200.5});
    if (f >= 100 && f < 400) rows.push_back({f, t, "b", 300.25, std::round(1e4 * (50 + t)) / 1e4});
  }
  return rows;
}

std::string Line(const DigitisedRow& r) {
  char line[160];
  std::snprintf(line, sizeof line, "%d,%.9f,%s,%.4f,%.4f,50.00,0\n", r.frame, r.time_s, r.marker.c_str(), r.u_px,
                r.v_px);
  return line;
}

std::vector<DetectedRow> Detected(const std::vector<DigitisedRow>& rows) {
  std::vector<DetectedRow> detected;
  for (const DigitisedRow& r : rows) detected.push_back({r, 50.0, 0});
  return detected;
}

// The rows spooled frame by frame, as run's digitising hands them on.
void Spool(const std::vector<DigitisedRow>& rows, DigitisedSpool* spool) {
  std::string error;
  ASSERT_TRUE(spool->Open({"cam1"}, &error)) << error;
  for (size_t k = 0; k < rows.size();) {
    size_t end = k;
    while (end < rows.size() && rows[end].frame == rows[k].frame) ++end;
    const std::vector<DigitisedRow> frame(rows.begin() + k, rows.begin() + end);
    ASSERT_TRUE(spool->Append(0, Detected(frame), &error)) << error;
    k = end;
  }
  ASSERT_TRUE(spool->Finish(0, &error)) << error;
}

void ExpectSameTracks(const CameraData& got, const CameraData& want) {
  ASSERT_EQ(got.tracks.size(), want.tracks.size());
  for (size_t i = 0; i < got.tracks.size(); ++i) {
    EXPECT_EQ(got.tracks[i].marker, want.tracks[i].marker);
    ASSERT_EQ(got.tracks[i].samples.size(), want.tracks[i].samples.size()) << got.tracks[i].marker;
    for (size_t k = 0; k < got.tracks[i].samples.size(); ++k) {
      const TrackSample& a = got.tracks[i].samples[k];
      const TrackSample& b = want.tracks[i].samples[k];
      EXPECT_EQ(a.frame, b.frame);
      EXPECT_EQ(a.time_s, b.time_s);
      EXPECT_NEAR(a.u_px, b.u_px, 1e-9);
      EXPECT_NEAR(a.v_px, b.v_px, 1e-9);
    }
  }
}

TEST(DigitisedSpool, ReadsBackByTimeWhatWentIn) {
  const auto rows = Rows();
  DigitisedSpool spool;
  Spool(rows, &spool);
  CameraData whole;
  DigitisedIssues issues;
  std::string error;
  ASSERT_TRUE(BuildCameraData("cam1", rows, &whole, &issues, &error)) << error;
  const CameraData& extent = spool.Extent(0);
  EXPECT_EQ(extent.name, "cam1");
  EXPECT_DOUBLE_EQ(extent.first_time_s, 0.1);
  EXPECT_DOUBLE_EQ(extent.last_time_s, 0.1 + 0.02 * 499);
  EXPECT_NEAR(extent.frame_period_s, 0.02, 1e-12);
  ASSERT_EQ(extent.tracks.size(), 2u);
  EXPECT_TRUE(extent.tracks[0].samples.empty());
  EXPECT_EQ(spool.FrameTimes(0).size(), 500u);

  std::shared_ptr<const CameraData> loaded;
  ASSERT_TRUE(spool.LoadWhole(0, &loaded, &error)) << error;
  ExpectSameTracks(*loaded, whole);

  // Two overlapping windows: the samples in their union, and
  // the whole recording's extent.
  const std::vector<CameraData> in_memory = {whole};
  const auto part_of = [&](double from, double to) {
    std::shared_ptr<const CameraData> part;
    std::string e;
    EXPECT_TRUE(CamerasInMemory(in_memory).Load(0, {{from, to}}, nullptr, &part, &e));
    return *part;
  };
  ASSERT_TRUE(spool.Load(0, {{2.0, 3.0}, {2.5, 4.0}}, nullptr, &loaded, &error)) << error;
  ExpectSameTracks(*loaded, part_of(2.0, 4.0));
  EXPECT_EQ(loaded->tracks[0].samples.front().time_s, 0.1 + 0.02 * 95);
  EXPECT_DOUBLE_EQ(loaded->first_time_s, 0.1);
  EXPECT_NEAR(loaded->frame_period_s, 0.02, 1e-12);
  // One marker only.
  const std::set<std::string> b = {"b"};
  ASSERT_TRUE(spool.Load(0, {{-1.0, 100.0}}, &b, &loaded, &error)) << error;
  ASSERT_EQ(loaded->tracks.size(), 1u);
  EXPECT_EQ(loaded->tracks[0].samples.size(), 300u);
  // One stretch of the recording as if it were the whole (drift windows).
  const CamerasWithin stretch(spool, {{2.0, 4.0}});
  EXPECT_DOUBLE_EQ(stretch.Extent(0).first_time_s, 0.1 + 0.02 * 95);
  EXPECT_DOUBLE_EQ(stretch.Extent(0).last_time_s, 0.1 + 0.02 * 195);
  ASSERT_TRUE(stretch.LoadWhole(0, &loaded, &error)) << error;
  ExpectSameTracks(*loaded, part_of(2.0, 4.0));
  EXPECT_EQ(loaded->first_time_s, stretch.Extent(0).first_time_s);
  // A window with nothing in it is empty, not an error.
  ASSERT_TRUE(spool.Load(0, {{50.0, 60.0}}, nullptr, &loaded, &error)) << error;
  EXPECT_TRUE(loaded->tracks.empty());
  EXPECT_DOUBLE_EQ(loaded->last_time_s, extent.last_time_s);
}

TEST(DigitisedSpool, CopiesOutTheCsvAsItCame) {
  const auto rows = Rows();
  DigitisedSpool spool;
  Spool(rows, &spool);
  std::string want = kHeader;
  for (const auto& r : rows) want += Line(r);
  const std::string path = ::testing::TempDir() + "/dltsync_spool_copy.csv";
  std::string error;
  {
    AtomicFileWriter out;
    ASSERT_TRUE(out.Open(path, &error)) << error;
    ASSERT_TRUE(spool.CopyTo(
        0, [&out](const std::string& piece, std::string* e) { return out.Write(piece, e); }, &error))
        << error;
    ASSERT_TRUE(out.Commit(&error)) << error;
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::string got(want.size() + 10, '\0');
  got.resize(std::fread(got.data(), 1, got.size(), f));
  std::fclose(f);
  std::remove(path.c_str());
  EXPECT_EQ(got, want);
}

TEST(DigitisedSpool, RefusesFramesOutOfOrderAndTimesGoingBack) {
  std::string error;
  DigitisedSpool spool;
  ASSERT_TRUE(spool.Open({"cam1"}, &error)) << error;
  const std::vector<DigitisedRow> f5 = {{5, 0.1, "a", 1, 2}}, f3 = {{3, 0.2, "a", 1, 2}};
  ASSERT_TRUE(spool.Append(0, Detected(f5), &error)) << error;
  EXPECT_FALSE(spool.Append(0, Detected(f3), &error));
  EXPECT_NE(error.find("out of order"), std::string::npos) << error;

  DigitisedSpool back;
  ASSERT_TRUE(back.Open({"cam1"}, &error)) << error;
  const std::vector<DigitisedRow> a = {{1, 0.5, "a", 1, 2}}, b = {{2, 0.4, "a", 1, 2}};
  ASSERT_TRUE(back.Append(0, Detected(a), &error));
  ASSERT_TRUE(back.Append(0, Detected(b), &error));
  EXPECT_FALSE(back.Finish(0, &error));
  EXPECT_NE(error.find("does not increase"), std::string::npos) << error;
}

// detect writes every detection; a marker seen twice in a frame is left out
// of that frame's tracks, and counted for the user's warning.
TEST(DigitisedSpool, RepeatedMarkersStayInTheCsvAndLeaveTheTracks) {
  DigitisedSpool spool;
  std::string error;
  ASSERT_TRUE(spool.Open({"cam1"}, &error)) << error;
  ASSERT_TRUE(spool.Append(0, Detected({{0, 0.0, "a", 1, 2}, {0, 0.0, "b", 3, 4}}), &error)) << error;
  ASSERT_TRUE(spool.Append(0, Detected({{1, 0.02, "a", 1, 2}, {1, 0.02, "a", 5, 6}, {1, 0.02, "b", 3, 4}}), &error));
  ASSERT_TRUE(spool.Append(0, Detected({{2, 0.04, "a", 1, 2}, {2, 0.04, "a", 5, 6}, {2, 0.04, "a", 7, 8}}), &error));
  ASSERT_TRUE(spool.Finish(0, &error)) << error;
  ASSERT_EQ(spool.repeated(0).Lines().size(), 1u);
  EXPECT_EQ(spool.repeated(0).Lines()[0].rfind("a: several rows in 2 frames (first 1, at most 3 in one)", 0), 0u)
      << spool.repeated(0).Lines()[0];
  std::shared_ptr<const CameraData> loaded;
  ASSERT_TRUE(spool.LoadWhole(0, &loaded, &error)) << error;
  ASSERT_NE(loaded->Find("a"), nullptr);
  EXPECT_EQ(loaded->Find("a")->samples.size(), 1u);
  EXPECT_EQ(loaded->Find("b")->samples.size(), 2u);
  std::string csv;
  ASSERT_TRUE(spool.CopyTo(0, CollectInto(&csv), &error)) << error;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 8);
}

// sync, calibrate and reconstruct spool their CSVs: in frame order they
// stream; in any other order (by marker) they are sorted first; either way
// the tracks are those of the rows.
TEST(SpoolUvCsv, GivesTheTracksOfTheFileInAnyRowOrder) {
  const auto rows = Rows();
  CameraData whole;
  DigitisedIssues issues;
  std::string error;
  ASSERT_TRUE(BuildCameraData("cam1", rows, &whole, &issues, &error)) << error;
  auto by_marker = rows;
  std::stable_sort(by_marker.begin(), by_marker.end(),
                   [](const DigitisedRow& a, const DigitisedRow& b) { return a.marker < b.marker; });
  for (const std::vector<DigitisedRow>* order : {&rows, static_cast<const std::vector<DigitisedRow>*>(&by_marker)}) {
    const std::string path = ::testing::TempDir() + "/dltsync_spool_uv.csv";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    const std::string text = FormatUvCsv(*order);
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    DigitisedSpool spool;
    ASSERT_TRUE(spool.Open({"cam1"}, &error)) << error;
    ASSERT_TRUE(SpoolUvCsv(path, {}, 0, &spool, &error)) << error;
    std::remove(path.c_str());
    std::shared_ptr<const CameraData> loaded;
    ASSERT_TRUE(spool.LoadWhole(0, &loaded, &error)) << error;
    ExpectSameTracks(*loaded, whole);
    EXPECT_EQ(spool.Extent(0).frame_period_s, whole.frame_period_s);
  }
  DigitisedSpool spool;
  ASSERT_TRUE(spool.Open({"cam1"}, &error)) << error;
  EXPECT_FALSE(SpoolUvCsv("/nonexistent/uv.csv", {}, 0, &spool, &error));
  EXPECT_NE(error.find("/nonexistent/uv.csv"), std::string::npos) << error;
}

// 3 markers over 100 frames, "m2" missing from a stretch, "m1" filled in one.
std::vector<TrajectorySample> Samples() {
  std::vector<TrajectorySample> samples;
  for (int f = 0; f < 100; ++f)
    for (int m = 0; m < 3; ++m) {
      if (m == 2 && f >= 40 && f < 60) continue;
      TrajectorySample s;
      s.time_s = 0.02 * f;
      s.marker = "m" + std::to_string(m);
      s.point_in_world = {0.1 * f, static_cast<double>(m), std::sin(0.1 * f)};
      s.rms_distance = m == 1 && f == 7 ? std::nan("") : 0.001 * m;
      s.filled = m == 1 && f == 7;
      s.cameras = 2 + m % 2;
      samples.push_back(s);
    }
  return samples;
}

TEST(TrajectorySpool, WritersGiveTheSameFilesAsFromMemory) {
  const auto samples = Samples();
  TrajectorySpool spool;
  std::string error;
  ASSERT_TRUE(spool.Open(&error)) << error;
  for (size_t from = 0; from < samples.size(); from += 100) {  // windows of about 33 frames
    const std::vector<TrajectorySample> window(samples.begin() + from,
                                               samples.begin() + std::min(samples.size(), from + 100));
    ASSERT_TRUE(spool.Append(window, &error)) << error;
  }
  const TrajectoriesInMemory memory(samples);
  EXPECT_EQ(spool.size(), samples.size());
  EXPECT_EQ(spool.frames(), 100u);
  EXPECT_EQ(spool.markers(), memory.markers());
  EXPECT_TRUE(spool.any_filled());
  size_t i = 0;
  ASSERT_TRUE(spool.ForEach(
      [&](const TrajectorySample& s) {
        const TrajectorySample& w = samples[i++];
        EXPECT_EQ(s.time_s, w.time_s);
        EXPECT_EQ(s.marker, w.marker);
        EXPECT_EQ(s.point_in_world, w.point_in_world);
        EXPECT_EQ(s.cameras, w.cameras);
        EXPECT_EQ(s.filled, w.filled);
        EXPECT_TRUE(s.rms_distance == w.rms_distance || (std::isnan(s.rms_distance) && std::isnan(w.rms_distance)));
        return true;
      },
      &error))
      << error;
  EXPECT_EQ(i, samples.size());
  const std::map<std::string, std::string> labels = {{"m1", "left_wrist"}};
  std::string csv, trc, c3d;
  ASSERT_TRUE(WritePointsCsv(spool, CollectInto(&csv), &error)) << error;
  ASSERT_TRUE(WriteTrc(spool, 50.0, "m", "points3d.trc", labels, CollectInto(&trc), &error)) << error;
  ASSERT_TRUE(WriteC3d(spool, 50.0, "m", labels, CollectInto(&c3d), &error)) << error;
  const TrajectoriesInMemory in_memory(samples);
  std::string csv_m, trc_m, c3d_m;
  ASSERT_TRUE(WritePointsCsv(in_memory, CollectInto(&csv_m), &error)) << error;
  ASSERT_TRUE(WriteTrc(in_memory, 50.0, "m", "points3d.trc", labels, CollectInto(&trc_m), &error)) << error;
  ASSERT_TRUE(WriteC3d(in_memory, 50.0, "m", labels, CollectInto(&c3d_m), &error)) << error;
  EXPECT_EQ(csv, csv_m);
  EXPECT_EQ(trc, trc_m);
  EXPECT_EQ(c3d, c3d_m);
  EXPECT_NE(trc.find("left_wrist"), std::string::npos);
}

TEST(TrajectorySpool, RefusesSamplesOutOfTimeOrder) {
  auto samples = Samples();
  TrajectorySpool spool;
  std::string error;
  ASSERT_TRUE(spool.Open(&error)) << error;
  ASSERT_TRUE(spool.Append({samples.begin() + 30, samples.end()}, &error)) << error;
  EXPECT_FALSE(spool.Append({samples.begin(), samples.begin() + 3}, &error));
  EXPECT_NE(error.find("order"), std::string::npos) << error;
}

}  // namespace
}  // namespace dltsync
