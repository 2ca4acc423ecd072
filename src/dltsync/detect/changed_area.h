// The parts of a video frame that changed since each was last searched for
// new tags, so that the tracker's periodic search need not cover the rest.
//
// A tag that no search found, standing still in front of a camera that
// stands still, is not found by searching the same pixels again: what is
// new to find is where the image changed (a tag carried into view, turned
// towards the camera, uncovered by a passing limb). The frame is summarised
// over blocks of kBlockPx x kBlockPx pixels by each block's mean m_b and
// standard deviation d_b (grey levels). Block b has changed when
//   | d_b(now) - g d_b(searched) | > min_change_grey   or
//   | m_b(now) - g m_b(searched) - s | > kMeanChanges x min_change_grey,
// (searched): the block when it was last searched; g and s the whole
// image's change of brightness, m(now) = g m(searched) + s fitted over all
// blocks by a line robust to the changed ones, which moves no tag:
// lighting, exposure.
// The changed blocks, joined where a block apart, are boxed and the boxes
// grown by grow_px (a tag's size: a tag that changed in one corner is
// searched whole).
//
// Why the spread, and the mean only at 3 times the threshold: H.264 does
// not follow a slow change of brightness everywhere at once. Flat patches
// of background keep the old grey in skipped blocks, then catch up by 3-6
// grey levels in one frame. On the gym-like sample
// (cluttered_circles.json, cam1, lit with a 5% gain varying over 3.1 s),
// the means alone at 4 grey levels marked large patches of background, so
// that 3 of 14 searches covered the whole frame; with the spread at 4 and
// the mean at 12, the changed blocks are the moving tags', and the searches
// cover 11-30% of the frame. A block mean of 64 pixels averages the sensor
// noise down to an eighth (2 grey levels: 0.35 between two frames).
// Units: pixels, grey levels.
#pragma once

#include <vector>

#include "dltsync/core/image.h"

namespace dltsync {

struct PixelBox {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;  // inclusive-exclusive
  long area() const { return static_cast<long>(u1 - u0) * (v1 - v0); }
};

class ChangedArea {
 public:
  static constexpr int kBlockPx = 8;
  static constexpr double kMeanChanges = 3.0;
  explicit ChangedArea(double min_change_grey) : min_change_grey_(min_change_grey) {}

  // Summarises `image`, the frame that Changed and MarkSearched then speak of.
  void Look(const GrayView& image);
  // Boxes around the blocks of the last frame looked at that changed since
  // they were last searched, grown by grow_px, within the image; the whole
  // image while no search was marked (or the frame's size changed).
  std::vector<PixelBox> Changed(int grow_px) const;
  // The blocks wholly inside `box` were searched in the last frame looked at.
  void MarkSearched(const PixelBox& box);
  // The blocks that `box` touches are taken as never searched, so that the
  // next search covers them whether they change or not (where a track was
  // dropped: the tag may be there, unchanged since a search that saw it).
  void Forget(const PixelBox& box);

 private:
  struct BlockRange {
    int c0, r0, c1, r1;  // inclusive-exclusive block columns and rows
  };
  BlockRange BlocksInside(const PixelBox& box) const;    // wholly inside it
  BlockRange BlocksTouching(const PixelBox& box) const;  // with a pixel in it
  PixelBox PixelsOf(const BlockRange& blocks) const;

  struct BlockStats {
    float mean = 0.0f, spread = 0.0f;  // of its pixels' grey levels: mean, standard deviation
  };
  double min_change_grey_;
  int width_ = 0, height_ = 0;        // of the last frame looked at, px
  int columns_ = 0, rows_ = 0;        // its blocks
  std::vector<BlockStats> now_;       // of the last frame looked at, row-major
  std::vector<BlockStats> searched_;  // each block's when it was last searched (NaN: never)
};

}  // namespace dltsync
