// The tag tracker on frames drawn from tag36h11's own patterns: every tag in
// every frame, at the centre it was drawn at, re-measured at its prediction
// (or found by region passes) once tracked and by a search for new tags
// every full_frame_interval frames (of what changed since it was last
// searched, after the first).
#include "dltsync/detect/tag_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <utility>

#include "dltsync/core/check.h"
#include "dltsync/core/image.h"
#include "dltsync/markers/tag_family.h"
#include "drawn_tag.h"

namespace dltsync {
namespace {

constexpr int kCellPx = 5;

void DrawTag(const TagFamily& family, int id, int u0, int v0, GrayImage* image) {
  testing::DrawTag(family, id, u0, v0, kCellPx, image);
}

// `frames` 640x360 mid-grey frames, each drawn by draw(f, &image) and
// tracked at 50 frames/s: every frame the tracker gives back, in order.
template <typename Draw>
std::vector<TrackedFrame> TrackDrawnFrames(TagTracker* tracker, int frames, Draw draw) {
  std::vector<TrackedFrame> tracked;
  for (int f = 0; f < frames; ++f) {
    GrayImage image(640, 360, 128);
    draw(f, &image);
    for (TrackedFrame& t : tracker->Process(image.view(), f / 50.0)) tracked.push_back(std::move(t));
  }
  for (TrackedFrame& t : tracker->Finish()) tracked.push_back(std::move(t));
  return tracked;
}

long DetectionsOf(const TrackedFrame& t, int id) {
  return std::count_if(t.detections.begin(), t.detections.end(), [&](const TagDetection& d) { return d.id == id; });
}

TEST(TagTracker, FollowsMovingTagsToTheirDrawnCentres) {
  const TagFamily family("tag36h11");
  ASSERT_TRUE(family.ok());
  int total = 0, at_border = 0;
  family.Pattern(0, &total, &at_border);
  const double size_px = total * kCellPx;
  for (const bool remeasure : {true, false}) {
    SCOPED_TRACE(remeasure ? "tracked tags re-measured" : "tracked tags searched by regions");
    TagTrackerOptions options;
    options.remeasure_tracked = remeasure;
    TagTracker tracker(options);
    ASSERT_TRUE(tracker.ok());
    constexpr int kFrames = 30;
    const auto u3 = [](int f) { return 40 + 3 * f; };
    const auto v3 = [](int f) { return 60 + f; };
    const auto u7 = [](int f) { return 400 - 2 * f; };
    std::vector<TrackedFrame> frames;
    for (int f = 0; f < kFrames; ++f) {
      GrayImage image(640, 360, 128);
      DrawTag(family, 3, u3(f), v3(f), &image);
      DrawTag(family, 7, u7(f), 200, &image);
      for (TrackedFrame& t : tracker.Process(image.view(), f / 50.0)) frames.push_back(std::move(t));
      EXPECT_LE(frames.size(), static_cast<size_t>(f + 1));
    }
    for (TrackedFrame& t : tracker.Finish()) frames.push_back(std::move(t));
    ASSERT_EQ(frames.size(), static_cast<size_t>(kFrames));
    for (int f = 0; f < kFrames; ++f) {
      const std::vector<TagDetection>& found = frames[f].detections;
      EXPECT_EQ(frames[f].serial, f);
      ASSERT_EQ(found.size(), 2u) << "frame " << f;
      EXPECT_EQ(found[0].id, 3);
      EXPECT_EQ(found[1].id, 7);
      // The centre of the drawn square, in OpenCV's convention (pixel centres).
      const Eigen::Vector2d want3(u3(f) + size_px / 2 - 0.5, v3(f) + size_px / 2 - 0.5);
      const Eigen::Vector2d want7(u7(f) + size_px / 2 - 0.5, 200 + size_px / 2 - 0.5);
      EXPECT_LT((found[0].centre_px - want3).norm(), 0.25) << "frame " << f;
      EXPECT_LT((found[1].centre_px - want7).norm(), 0.25) << "frame " << f;
      EXPECT_EQ(found[0].hamming, 0);
    }
    // Frames 0, 10 and 20 are searched whole; in the rest each tag is
    // re-measured at its prediction, or searched by its region.
    EXPECT_EQ(tracker.full_frame_passes(), 3);
    if (remeasure) {
      EXPECT_EQ(tracker.remeasured(), 2 * (kFrames - 1)) << "every frame after the first";
      EXPECT_EQ(tracker.roi_passes(), 2) << "the first frame's, measuring what its search found";
    } else {
      EXPECT_EQ(tracker.remeasured(), 0);
      EXPECT_GE(tracker.roi_passes(), 2 * (kFrames - 3));
    }
  }
}

// With --tag-centres model every detection, found by the search or
// re-measured, is the pattern's fit (tag_model_fit.h): small tags (3 px
// cells) drawn sharp, moving a whole pixel or more a frame, to within 0.01 px
// of their drawn centres, and each fit started from its track's last blur.
TEST(TagTracker, FitsEveryDetectionsPatternWhenAskedTo) {
  const TagFamily family("tag36h11");
  int total = 0, at_border = 0;
  family.Pattern(0, &total, &at_border);
  constexpr int kCell = 3, kFrames = 12;
  TagTrackerOptions options;
  options.detector.centres = TagCentres::kModel;
  TagTracker tracker(options);
  ASSERT_TRUE(tracker.ok());
  const auto u = [](int f) { return 100 + 2 * f; };
  const auto v = [](int f) { return 80 + f; };
  const std::vector<TrackedFrame> frames = TrackDrawnFrames(&tracker, kFrames, [&](int f, GrayImage* image) {
    testing::DrawTag(family, 4, u(f), v(f), kCell, image);
    testing::DrawTag(family, 9, 400 - 3 * f, 150, kCell, image);
  });
  ASSERT_EQ(frames.size(), static_cast<size_t>(kFrames));
  const double half = total * kCell / 2.0;
  for (int f = 0; f < kFrames; ++f) {
    ASSERT_EQ(frames[f].detections.size(), 2u) << "frame " << f;
    const TagDetection& d4 = frames[f].detections[0];
    const TagDetection& d9 = frames[f].detections[1];
    EXPECT_TRUE(d4.model_fitted() && d9.model_fitted()) << "frame " << f;
    EXPECT_LT((d4.centre_px - Eigen::Vector2d(u(f) + half - 0.5, v(f) + half - 0.5)).norm(), 0.01) << "frame " << f;
    EXPECT_LT((d9.centre_px - Eigen::Vector2d(400 - 3 * f + half - 0.5, 150 + half - 0.5)).norm(), 0.01)
        << "frame " << f;
    EXPECT_LT(d4.blur_px2.trace(), 0.01) << "drawn sharp";
  }
  EXPECT_EQ(tracker.model_fits(), 2 * kFrames);
}

// With --tag-centres auto (kModelWhereMoving) a tag moving 2 px a frame is
// fitted in every frame, and a still one in its first, again in its second
// (whose corners the re-measure gives, the first's libapriltag) and then
// every still_refit_frames-th, carrying the last fit's shift in between:
// both within 0.01 px of their drawn centres in every frame.
TEST(TagTracker, FitsMovingTagsEveryFrameAndStillOnesNowAndThen) {
  const TagFamily family("tag36h11");
  int total = 0, at_border = 0;
  family.Pattern(0, &total, &at_border);
  constexpr int kCell = 3, kFrames = 12;
  TagTrackerOptions options;
  options.detector.centres = TagCentres::kModelWhereMoving;
  ASSERT_EQ(options.still_refit_frames, 10);
  TagTracker tracker(options);
  ASSERT_TRUE(tracker.ok());
  const auto u = [](int f) { return 400 - 2 * f; };
  const std::vector<TrackedFrame> frames = TrackDrawnFrames(&tracker, kFrames, [&](int f, GrayImage* image) {
    testing::DrawTag(family, 4, 100, 80, kCell, image);
    testing::DrawTag(family, 9, u(f), 150, kCell, image);
  });
  ASSERT_EQ(frames.size(), static_cast<size_t>(kFrames));
  const double half = total * kCell / 2.0;
  for (int f = 0; f < kFrames; ++f) {
    ASSERT_EQ(frames[f].detections.size(), 2u) << "frame " << f;
    const TagDetection& still = frames[f].detections[0];
    const TagDetection& moving = frames[f].detections[1];
    EXPECT_EQ(still.model_fit_age, f == 0 ? 0 : (f - 1) % 10) << "frame " << f;
    EXPECT_LT((still.centre_px - Eigen::Vector2d(100 + half - 0.5, 80 + half - 0.5)).norm(), 0.01) << "frame " << f;
    EXPECT_TRUE(moving.model_fitted()) << "frame " << f << " (the first: seeded, not yet moved, fitted as still)";
    EXPECT_LT((moving.centre_px - Eigen::Vector2d(u(f) + half - 0.5, 150 + half - 0.5)).norm(), 0.01) << "frame " << f;
  }
  EXPECT_EQ(tracker.model_fits(), kFrames + 3);
  EXPECT_EQ(tracker.model_shifts_carried(), kFrames - 3);
}

// An id at two places is given at both, untracked: fitted all the same
// (its pattern taken from the family then, as no track has it).
TEST(TagTracker, FitsAnIdGivenAtTwoPlaces) {
  const TagFamily family("tag36h11");
  TagTrackerOptions options;
  options.detector.centres = TagCentres::kModel;
  TagTracker tracker(options);
  const std::vector<TrackedFrame> frames = TrackDrawnFrames(&tracker, 2, [&](int, GrayImage* image) {
    testing::DrawTag(family, 6, 100, 80, 3, image);
    testing::DrawTag(family, 6, 300, 180, 3, image);
  });
  ASSERT_EQ(frames.size(), 2u);
  for (const TrackedFrame& f : frames) {
    ASSERT_EQ(f.detections.size(), 2u);
    for (const TagDetection& d : f.detections) EXPECT_TRUE(d.model_fitted());
  }
}

TEST(TagTracker, ALostTagIsFoundAgainWhereItWas) {
  const TagFamily family("tag36h11");
  TagTracker tracker(TagTrackerOptions{});
  for (int f = 0; f < 20; ++f) {
    GrayImage image(320, 240, 128);
    const bool hidden = f >= 5 && f < 8;  // a limb passes in front of it
    if (!hidden) DrawTag(family, 11, 100, 80, &image);
    for (const TrackedFrame& t : tracker.Process(image.view(), f / 50.0)) {
      const bool was_hidden = t.serial >= 5 && t.serial < 8;
      EXPECT_EQ(t.detections.size(), was_hidden ? 0u : 1u) << "frame " << t.serial;
    }
  }
  EXPECT_EQ(tracker.Finish().size(), 10u) << "the last full_frame_interval frames are held to the end";
  EXPECT_EQ(tracker.full_frame_passes(), 2) << "found again by its region, not by waiting for a whole-frame pass";
}

// A still tag hidden for longer than max_missing_frames between two
// searches, and back in view before the next: its place looks as it did at
// the last search, so only because its dropped track is forgotten there
// does the next search cover it, find it and follow it back.
TEST(TagTracker, ATagLostBetweenSearchesIsSearchedForWhereItsTrackEnded) {
  const TagFamily family("tag36h11");
  TagTrackerOptions options;
  options.max_missing_frames = 5;
  TagTracker tracker(options);
  const auto hidden = [](int f) { return f >= 11 && f < 18; };  // dropped at frame 17
  const std::vector<TrackedFrame> frames = TrackDrawnFrames(&tracker, 40, [&](int f, GrayImage* image) {
    DrawTag(family, 1, 40, 40, image);
    if (!hidden(f)) DrawTag(family, 11, 300, 150, image);
  });
  ASSERT_EQ(frames.size(), 40u);
  for (const TrackedFrame& t : frames) EXPECT_EQ(DetectionsOf(t, 11), hidden(t.serial) ? 0 : 1) << "frame " << t.serial;
  EXPECT_EQ(tracker.found_looking_back(), 2) << "frames 18 and 19, before the search of frame 20 found it";
}

// A still tag hidden for 5 frames: its region is searched while it has been
// missing for at most region_every_frame_missing (4) frames, then only on
// the next search's frame (20), which finds it and follows it back through
// the frames its region was not searched in (16 to 19). With a region every
// frame it is found at once, and none looking back.
TEST(TagTracker, ATagMissingForLongerIsLookedForAtTheSearchesAndFollowedBack) {
  const TagFamily family("tag36h11");
  for (const int every_frame_missing : {4, 100}) {
    SCOPED_TRACE("region_every_frame_missing " + std::to_string(every_frame_missing));
    TagTrackerOptions options;
    options.region_every_frame_missing = every_frame_missing;
    TagTracker tracker(options);
    const auto hidden = [](int f) { return f >= 11 && f < 16; };
    const std::vector<TrackedFrame> frames = TrackDrawnFrames(&tracker, 30, [&](int f, GrayImage* image) {
      DrawTag(family, 1, 40, 40, image);
      if (!hidden(f)) DrawTag(family, 11, 300, 150, image);
    });
    ASSERT_EQ(frames.size(), 30u);
    for (const TrackedFrame& t : frames)
      EXPECT_EQ(DetectionsOf(t, 11), hidden(t.serial) ? 0 : 1) << "frame " << t.serial;
    EXPECT_EQ(tracker.found_looking_back(), every_frame_missing == 4 ? 4 : 0);
  }
}

// A tag that comes into view between two whole-frame searches is found by
// the next one and followed back to the frame it appeared in; a faint one
// too (its black and white 30 grey levels apart on a mid-grey wall), though
// the searches after the first frame leave flat neighbourhoods out
// (search_min_white_black_diff, 20 grey levels).
TEST(TagTracker, ANewTagIsFollowedBackToTheFrameItAppearedIn) {
  const TagFamily family("tag36h11");
  for (const auto& colours : {std::pair<unsigned char, unsigned char>{0, 255}, {113, 143}}) {
    const unsigned char black = colours.first, white = colours.second;
    SCOPED_TRACE("black " + std::to_string(black) + ", white " + std::to_string(white));
    TagTracker tracker(TagTrackerOptions{});
    const std::vector<TrackedFrame> frames = TrackDrawnFrames(&tracker, 30, [&](int f, GrayImage* image) {
      DrawTag(family, 1, 40, 40, image);                                                        // tracked from frame 0
      if (f >= 3) testing::DrawTag(family, 9, 200 + 4 * f, 150, kCellPx, image, black, white);  // from frame 3, moving
    });
    ASSERT_EQ(frames.size(), 30u);
    for (const TrackedFrame& t : frames) EXPECT_EQ(DetectionsOf(t, 9), t.serial >= 3 ? 1 : 0) << "frame " << t.serial;
    EXPECT_EQ(tracker.found_looking_back(), 7) << "frames 3 to 9, before the search of frame 10 found it";
  }
}

// The searches after the first cover what changed since each part of the
// frame was last searched (search_min_change_grey): nothing of a still
// scene, and around a tag put down between two searches, which the next
// finds and follows back. With 0, the whole frame every time.
TEST(TagTracker, SearchesWhatChangedAndFindsWhatCameIntoView) {
  const TagFamily family("tag36h11");
  for (const double min_change : {4.0, 0.0}) {
    SCOPED_TRACE("search_min_change_grey " + std::to_string(min_change));
    TagTrackerOptions options;
    options.search_min_change_grey = min_change;
    TagTracker tracker(options);
    const std::vector<TrackedFrame> frames = TrackDrawnFrames(&tracker, 30, [&](int f, GrayImage* image) {
      DrawTag(family, 1, 40, 40, image);
      if (f >= 13) DrawTag(family, 9, 400, 200, image);  // put down at frame 13
    });
    ASSERT_EQ(frames.size(), 30u);
    for (const TrackedFrame& t : frames) EXPECT_EQ(DetectionsOf(t, 9), t.serial >= 13 ? 1 : 0) << "frame " << t.serial;
    EXPECT_EQ(tracker.full_frame_passes(), 3);
    if (min_change > 0) {
      // Frame 0 whole, frame 10 nothing, frame 20 the new tag's box.
      EXPECT_GT(tracker.searched_share(), 1.0 / 3);
      EXPECT_LT(tracker.searched_share(), 1.2 / 3);
    } else {
      EXPECT_DOUBLE_EQ(tracker.searched_share(), 1.0);
    }
  }
}

// An id at two places: a still tag tracked from the first frame, and a
// moving one carried into view at frame 5. The search of frame 10 covers
// only what changed, where it finds the second; with the first where its
// track has it, that is two places: both are given and the id is not
// tracked. The searches after it cover the whole frame, so that each sees
// every place of the id.
TEST(TagTracker, AnIdCarriedIntoViewBesideItsTrackedTwinIsGivenAtBothPlaces) {
  const TagFamily family("tag36h11");
  TagTracker tracker(TagTrackerOptions{});
  const std::vector<TrackedFrame> frames = TrackDrawnFrames(&tracker, 40, [&](int f, GrayImage* image) {
    DrawTag(family, 5, 40, 40, image);
    DrawTag(family, 1, 500, 40, image);  // tracked throughout (with nothing tracked, every frame is searched)
    if (f >= 5) DrawTag(family, 5, 300 + 3 * f, 200, image);
  });
  ASSERT_EQ(frames.size(), 40u);
  for (const TrackedFrame& t : frames)
    EXPECT_EQ(DetectionsOf(t, 5), t.serial < 10 ? 1 : t.serial % 10 == 0 ? 2 : 0) << "frame " << t.serial;
}

// The searches' decimations divide by min_searched_tag_px: 0 would ask
// libapriltag for an infinite decimation, so the tracker refuses it (and a
// negative overlap) when made, as a programming error.
TEST(TagTracker, RefusesOptionsThatWouldDivideTheSearchByZero) {
  TagTrackerOptions options;
  options.min_searched_tag_px = 0.0;
  EXPECT_THROW(TagTracker{options}, CheckError);
  options.min_searched_tag_px = 12.0;
  options.first_search_overlap_px = -1;
  EXPECT_THROW(TagTracker{options}, CheckError);
  options.first_search_overlap_px = 0;  // one piece
  EXPECT_NO_THROW(TagTracker{options});
}

// libapriltag decimates by 1.5 or a whole number and scales quads back by
// the factor asked for: others would put every quad in the wrong place.
// A frame with nothing tracked is searched in pieces (two strips and the
// whole frame coarsely: first_search_overlap_px): tags of every size are
// found, wherever they lie against the pieces' edges, as in one piece. On a
// 1280x720 frame the strips are rows 0-456 and 264-720.
TEST(TagTracker, TheFirstSearchInPiecesFindsTagsOfEverySizeAsInOnePiece) {
  const TagFamily family("tag36h11");
  struct Drawn {
    int id, u0, v0, cell_px;
  };
  const std::vector<Drawn> drawn = {{0, 40, 448, 2},     // 20 px, across the top strip's last row
                                    {1, 120, 256, 2},    // 20 px, across the bottom strip's first row
                                    {2, 220, 335, 5},    // 50 px, across the middle
                                    {3, 340, 270, 18},   // 180 px, across the middle, whole in the top strip
                                    {4, 600, 160, 40},   // 400 px, in neither strip whole: the coarse search's
                                    {5, 1100, 40, 3},    // 30 px, far from every edge
                                    {6, 1100, 350, 2}};  // 20 px, across the middle: the strips' overlap's
  GrayImage image(1280, 720, 128);
  for (const Drawn& d : drawn) testing::DrawTag(family, d.id, d.u0, d.v0, d.cell_px, &image);
  // In one piece; in pieces on 2 workers (detect) and on 1 (run).
  std::vector<TagDetection> found[3];
  for (int pass = 0; pass < 3; ++pass) {
    TagTrackerOptions options;
    if (pass == 0) options.first_search_overlap_px = 0;
    options.first_search_workers = pass == 2 ? 1 : 2;
    TagTracker tracker(options);
    ASSERT_TRUE(tracker.ok());
    for (const TrackedFrame& t : tracker.Process(image.view(), 0.0)) found[pass] = t.detections;
    for (const TrackedFrame& t : tracker.Finish()) found[pass] = t.detections;
  }
  for (int pass = 0; pass < 3; ++pass) {
    SCOPED_TRACE(pass == 0 ? "in one piece" : pass == 1 ? "in pieces on 2 workers" : "in pieces on 1");
    ASSERT_EQ(found[pass].size(), drawn.size());
    for (size_t i = 0; i < drawn.size(); ++i) {
      const Drawn& d = drawn[i];
      const double half = 5.0 * d.cell_px;  // tag36h11: 10 cells across, its white border included
      EXPECT_EQ(found[pass][i].id, d.id);
      EXPECT_LT((found[pass][i].centre_px - Eigen::Vector2d(d.u0 + half - 0.5, d.v0 + half - 0.5)).norm(), 0.25)
          << "tag " << d.id;
    }
  }
  for (size_t i = 0; i < drawn.size(); ++i) {
    EXPECT_LT((found[0][i].centre_px - found[1][i].centre_px).norm(), 0.05) << "tag " << drawn[i].id;
    EXPECT_EQ(found[1][i].centre_px, found[2][i].centre_px) << "tag " << drawn[i].id;
  }
}

TEST(AprilTagDetector, DecimatesOnlyByFactorsLibapriltagSupports) {
  EXPECT_EQ(SupportedDecimation(1.0f), 1.0f);
  EXPECT_EQ(SupportedDecimation(1.4f), 1.0f);
  EXPECT_EQ(SupportedDecimation(1.7f), 1.5f);
  EXPECT_EQ(SupportedDecimation(2.0f), 2.0f);
  EXPECT_EQ(SupportedDecimation(2.9f), 2.0f);
  EXPECT_EQ(SupportedDecimation(3.0f), 3.0f);
  const TagFamily family("tag36h11");
  GrayImage image(640, 360, 128);
  DrawTag(family, 4, 300, 100, &image);
  AprilTagOptions options;
  options.quad_decimate = 1.7f;  // taken as 1.5
  const std::vector<TagDetection> found = AprilTagDetector(options).Detect(image.view());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LT((found[0].centre_px - Eigen::Vector2d(300 + 25 - 0.5, 100 + 25 - 0.5)).norm(), 0.25);
}

// Tag 4 of tag36h11 with two of its data cells inverted (the cell at row 2,
// columns 3 and 5): found only where 2 bits are corrected.
GrayImage TagWithTwoBitsWrong() {
  const TagFamily family("tag36h11");
  GrayImage image(640, 360, 128);
  DrawTag(family, 4, 300, 100, &image);
  for (int cell : {3, 5})
    for (int y = 0; y < kCellPx; ++y)
      for (int x = 0; x < kCellPx; ++x) {
        std::uint8_t& p = image.pixels[(100 + 3 * kCellPx + y) * image.width + 300 + (cell + 1) * kCellPx + x];
        p = 255 - p;
      }
  return image;
}

// Detectors of one family share its decoding table (apriltag_detector.cc):
// the one made first may go first, the others still decode, a tag with two
// bits flipped too, and one made afterwards uses the same table.
TEST(AprilTagDetector, DetectorsShareTheFamilysTableWhateverOrderTheyGo) {
  const GrayImage image = TagWithTwoBitsWrong();
  AprilTagOptions options;
  auto first = std::make_unique<AprilTagDetector>(options);
  const AprilTagDetector second(options);
  first.reset();
  const std::vector<TagDetection> found = second.Detect(image.view());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, 4);
  EXPECT_EQ(found[0].hamming, 2);
  const AprilTagDetector third(options);
  ASSERT_EQ(third.Detect(image.view()).size(), 1u);
}

// A table built ahead (while a video opens) gives a value, and a detector
// made while it is being built decodes with 2 bits corrected, as asked;
// once that detector is gone, the table the value holds still serves the
// next.
TEST(AprilTagDetector, ATableBuiltAheadServesTheDetectorsMadeMeanwhile) {
  const GrayImage image = TagWithTwoBitsWrong();
  AprilTagOptions options;
  std::future<std::shared_ptr<const void>> ahead = BuildFamilyTableAhead(options);
  auto meanwhile = std::make_unique<AprilTagDetector>(options);
  const std::shared_ptr<const void> table = ahead.get();
  ASSERT_NE(table, nullptr);
  std::vector<TagDetection> found = meanwhile->Detect(image.view());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].hamming, 2);
  meanwhile.reset();
  const AprilTagDetector after(options);
  found = after.Detect(image.view());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, 4);
}

// Consecutive fields sample alternate rows, so a still tag's fit shift is
// not carried from one field to the next: fitted in every field.
TEST(TagTracker, FieldsFitStillTagsInEveryField) {
  EXPECT_EQ(TagTrackerOptions{}.still_refit_frames, 10);
  EXPECT_EQ(ForFields(TagTrackerOptions{}).still_refit_frames, 1);
}

// Fields of interlaced video are half as tall: the frames' decimation of 2
// loses small tags there, ForFields keeps them (issue 17: 2,722 against 3,941
// detections on a 25i pair).
TEST(TagTracker, FieldsKeepTheirSmallTagsWithTheFieldOptions) {
  const TagFamily family("tag36h11");
  constexpr int kCell = 2;  // 20 px tags in the frame, 10 px tall in a field
  int found[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    TagTracker tracker(pass == 0 ? TagTrackerOptions{} : ForFields(TagTrackerOptions{}));
    for (int f = 0; f < 20; ++f) {
      GrayImage frame(640, 360, 128);
      // From the second frame on (the first is searched at full resolution).
      for (int id = 0; id < 6 && f > 0; ++id)
        testing::DrawTag(family, id, 40 + 95 * id + f, 100 + 20 * (id % 3), kCell, &frame);
      GrayImage field(640, 180);  // the top field: every other row
      for (int r = 0; r < 180; ++r)
        std::copy_n(frame.pixels.begin() + 2 * r * 640, 640, field.pixels.begin() + r * 640);
      for (const TrackedFrame& t : tracker.Process(field.view(), f / 50.0))
        found[pass] += static_cast<int>(t.detections.size());
    }
    for (const TrackedFrame& t : tracker.Finish()) found[pass] += static_cast<int>(t.detections.size());
  }
  EXPECT_EQ(found[1], 6 * 19) << "with the field options";
  EXPECT_LT(found[0], found[1]) << "the frames' options lose some (else this test shows nothing)";
  const TagTrackerOptions fields = ForFields(TagTrackerOptions{});
  EXPECT_EQ(fields.full_frame_decimate, 1.0f);
  EXPECT_EQ(fields.detector.quad_decimate, 1.0f);
}

}  // namespace
}  // namespace dltsync
