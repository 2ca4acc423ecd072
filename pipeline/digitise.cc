#include "pipeline/digitise.h"

#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <memory>

#include "dltsync/core/check.h"
#include "dltsync/io/interrupt_cleanup.h"
#include "dltsync/io/marker_positions.h"
#include "dltsync/video/decode_ahead.h"
#include "pipeline/overlay.h"

namespace dltsync {
namespace {

// A frame whose rows are final, with what the overlay draws them on.
struct DigitisedFrame {
  DecodedFrame frame;  // frame.gray is held when the overlay is drawn, else nothing
  std::vector<DetectedRow> rows;
};

// The tracker's searches in one piece, on its own thread: the decoding
// thread takes the other core (and run digitises two videos side by side).
// So detect and run find the same tags, on any machine. (A frame with
// nothing tracked is searched in the same pieces on any machine, shared out
// over TagTrackerOptions::first_search_workers: the decoder waits for it.)
// Shared out over 2 workers instead (strips), detect took 0.86-0.91 s
// against 0.83-0.87 s on the gym-like 720p clip, 1.63-1.65 s against
// 1.55-1.61 s at 1080p.
TagTrackerOptions OnOneThread(TagTrackerOptions options) {
  options.detector.threads = 1;
  return options;
}

// Each frame's markers, of the one kind asked for, in full-frame rows. One
// detector per kind (libapriltag's decoding tables alone take 36.5 MB for
// tag36h11). The trackers give their frames back late (the tag tracker
// looks back from each whole-frame search, tag_tracker.h; the blob tracker
// holds a track's first step until its next match confirms it,
// blob_tracker.h): the frames wait here meanwhile.
class FrameDigitiser {
 public:
  // fields: the images are fields of interlaced video (half height);
  // keep_images: the overlay needs each frame's image with its rows.
  FrameDigitiser(const DigitiseOptions& options, bool fields, bool keep_images) : keep_images_(keep_images) {
    if (options.aruco)
      charuco_ = std::make_unique<CharucoDetector>(*options.aruco);
    else if (options.blobs)
      blobs_ = std::make_unique<BlobTracker>(*options.blobs);
    else
      tags_ = std::make_unique<TagTracker>(OnOneThread(fields ? ForFields(options.tags) : options.tags));
  }
  // Takes the next frame; appends to *ready the frames now final, in order.
  void Push(const DecodedFrame& frame, std::vector<DigitisedFrame>* ready) {
    DigitisedFrame f{frame, {}};
    f.frame.gray = keep_images_ ? frame.gray.Kept() : SharedGray{};
    waiting_.push_back(std::move(f));
    ++pushed_;
    if (charuco_) {
      for (const ArucoPoint& p : charuco_->Detect(frame.gray.view)) Add(p.name, p.uv_px, 0.0, 0, &waiting_.back());
      tracked_up_to_ = waiting_.size();
      PassOn(ready);
    } else if (blobs_) {
      HandTracked(blobs_->Process(frame.gray.view, frame.time_s), ready);
    } else {
      HandTracked(tags_->Process(frame.gray, frame.time_s), ready);
    }
  }
  // At the end of the video: every frame still waiting.
  void Finish(std::vector<DigitisedFrame>* ready) {
    if (tags_) HandTracked(tags_->Finish(), ready);
    if (blobs_) HandTracked(blobs_->Finish(), ready);
  }
  int full_frame_passes() const { return tags_ ? tags_->full_frame_passes() : 0; }
  double searched_share() const { return tags_ ? tags_->searched_share() : 0.0; }
  int roi_passes() const { return tags_ ? tags_->roi_passes() : 0; }
  long long overlapping_left_out() const { return tags_ ? tags_->overlapping_left_out() : 0; }
  long long found_looking_back() const { return tags_ ? tags_->found_looking_back() : 0; }
  long long remeasured() const { return tags_ ? tags_->remeasured() : 0; }
  long long model_fitted_rows() const { return model_fitted_rows_; }
  long long model_carried_rows() const { return model_carried_rows_; }

 private:
  static void Add(const std::string& marker, const Eigen::Vector2d& uv_field, double margin, int hamming,
                  DigitisedFrame* f) {
    f->rows.push_back(
        {{f->frame.index, f->frame.time_s, marker, uv_field.x(), FrameRow(uv_field.y(), f->frame.field_parity)},
         margin,
         hamming});
  }
  void AddRows(const TrackedFrame& t, DigitisedFrame* f) {
    for (const TagDetection& d : t.detections) {
      Add("tag" + std::to_string(d.id), d.centre_px, d.decision_margin, d.hamming, f);
      model_fitted_rows_ += d.model_fitted() ? 1 : 0;
      model_carried_rows_ += d.model_fit_age > 0 ? 1 : 0;
    }
  }
  // The margin column holds the blob's peak contrast (grey levels).
  static void AddRows(const BlobFrame& t, DigitisedFrame* f) {
    for (const TrackedBlob& b : t.blobs) Add(b.name, b.blob.centre_px, b.blob.contrast, 0, f);
  }
  // A tracker's frames (in order, each the oldest waiting) with their rows;
  // then every frame that has its rows goes on.
  template <typename Tracked>
  void HandTracked(const std::vector<Tracked>& tracked, std::vector<DigitisedFrame>* ready) {
    for (const Tracked& t : tracked) {
      // The trackers give the frames back in the order they were taken.
      DLTSYNC_CHECK(tracked_up_to_ < waiting_.size() &&
                    t.serial == static_cast<int>(pushed_ - waiting_.size() + tracked_up_to_));
      AddRows(t, &waiting_[tracked_up_to_++]);
    }
    PassOn(ready);
  }
  // The frames that have their rows, waiting_[0, tracked_up_to_), go on.
  void PassOn(std::vector<DigitisedFrame>* ready) {
    for (; tracked_up_to_ > 0; --tracked_up_to_) {
      ready->push_back(std::move(waiting_.front()));
      waiting_.pop_front();
    }
  }

  bool keep_images_;
  std::deque<DigitisedFrame> waiting_;
  size_t tracked_up_to_ = 0;          // waiting_[0, tracked_up_to_) have their rows
  size_t pushed_ = 0;                 // frames taken so far
  long long model_fitted_rows_ = 0;   // rows of tags fitted by their pattern (tag_model_fit.h)
  long long model_carried_rows_ = 0;  // rows of still tags carrying a fit's shift (tag_tracker.h)
  std::unique_ptr<TagTracker> tags_;
  std::unique_ptr<CharucoDetector> charuco_;
  std::unique_ptr<BlobTracker> blobs_;
};

std::string MarkerKind(const DigitiseOptions& o) {
  if (o.blobs) return std::string(o.blobs->blobs.bright ? "bright" : "dark") + " blob";
  if (o.aruco) return o.aruco->dictionary;
  return o.tags.detector.family;
}

// Why decoding or digitising the whole media failed, or "" when it did not.
std::string MediaFailure(const std::string& media, const VideoReader& reader, const DigitiseOptions& options,
                         long long detections) {
  const DecodeStats& s = reader.stats();
  if (!reader.error().empty() || s.truncated)
    return media + ": the video is damaged or truncated: decoded " + std::to_string(s.frames) + " frames" +
           (s.container_duration_s > 0
                ? " of the " + std::to_string(static_cast<int>(std::lround(s.container_duration_s * s.nominal_fps))) +
                      " its container declares"
                : std::string()) +
           (reader.error().empty() ? "" : " (" + reader.error() + ")");
  if (s.frames == 0) return media + ": no frame could be decoded";
  if (detections == 0)
    return media + ": no " + MarkerKind(options) + " marker found in " + std::to_string(s.frames) + " frames";
  return "";
}

// What users trip over in the decoding: VFR, gaps, repeats, rotation.
std::vector<std::string> DecodeWarnings(const DecodeStats& s) {
  std::vector<std::string> warnings;
  char line[256];
  if (s.repeated_timestamps) {
    std::snprintf(line, sizeof line, "%d frames repeat the previous timestamp", s.repeated_timestamps);
    warnings.push_back(line);
  }
  if (s.timestamp_gaps) {
    std::snprintf(line, sizeof line, "%d timestamp gaps longer than 1.5 frames (dropped frames?)", s.timestamp_gaps);
    warnings.push_back(line);
  }
  if (s.variable_frame_rate) {
    std::snprintf(line, sizeof line, "variable frame rate: steps from %.3f to %.3f ms; the CSV keeps the true times",
                  s.min_step_s * 1e3, s.max_step_s * 1e3);
    warnings.push_back(line);
  }
  if (s.container_frames > 0 && s.container_frames != s.frames) {
    std::snprintf(line, sizeof line, "the container claims %lld frames, %d were decoded", s.container_frames, s.frames);
    warnings.push_back(line);
  }
  if (s.rotation_deg != 0.0) {
    std::snprintf(line, sizeof line, "rotation metadata of %.0f degrees: coordinates are of the stored frames",
                  s.rotation_deg);
    warnings.push_back(line);
  }
  return warnings;
}

}  // namespace

bool DigitiseOptions::IsValid(std::string* error) const {
  if (aruco && blobs) {
    *error = "blobs go with neither ArUco markers nor a ChArUco board";
    return false;
  }
  if (aruco && !CharucoDetector(*aruco).ok()) {
    *error = "'" + aruco->dictionary + "': not an OpenCV dictionary (DICT_4X4_50, ...)";
    return false;
  }
  if (blobs) return blobs->blobs.IsValid(error);
  if (!aruco && !tags.detector.IsValid(error)) return false;
  return true;
}

bool Digitise(const std::string& media, const DigitiseOptions& options, const DetectionSink& sink,
              const std::function<void(int)>& progress, DigitiseSummary* summary, std::string* error) {
  *summary = DigitiseSummary{};
  if (!options.IsValid(error)) return false;
  // libapriltag's table is built while the video opens.
  const std::future<std::shared_ptr<const void>> table = options.aruco || options.blobs
                                                             ? std::future<std::shared_ptr<const void>>()
                                                             : BuildFamilyTableAhead(options.tags.detector);
  VideoReader reader;
  if (!reader.Open(media, options.video, error)) return false;
  std::unique_ptr<FrameDigitiser> digitiser;  // made at the first frame, which says if they are fields
  // The overlay goes to a temporary, renamed only if the digitising succeeds.
  const std::string overlay_temp = options.overlay_path + ".partial.mp4";
  std::unique_ptr<OverlayWriter> overlay;
  InterruptGuard unfinished;
  if (!options.overlay_path.empty()) {
    overlay = std::make_unique<OverlayWriter>(overlay_temp);
    unfinished.Add(overlay_temp);
  }
  const auto fail = [&](const std::string& message) {
    *error = message;
    overlay.reset();
    std::error_code ignored;
    if (!options.overlay_path.empty()) std::filesystem::remove(overlay_temp, ignored);
    return false;
  };
  DecodedFrame frame;
  std::vector<DigitisedFrame> ready;
  const auto hand_on = [&]() {
    for (DigitisedFrame& f : ready) {
      summary->detections += static_cast<long long>(f.rows.size());
      if (overlay && !overlay->Write(f.frame, f.rows, error)) return false;
      if (!sink(f.rows, error)) return false;
    }
    ready.clear();
    return true;
  };
  // Decoded on a thread of its own, ahead of the digitising
  // (DigitiseOptions::frames_ahead), also where run digitises two videos
  // side by side: the frames ahead are the decoder's own, not copies, and
  // the last video then has both cores. On the gym-like scene of
  // bench/run_speed.sh, run of its 3 cameras took 2.77 s against 2.97 s
  // without (4 frames ahead), the pair 1.95 s against 1.95-2.15 s (152-169
  // MB against 143 MB).
  DecodeAhead ahead(&reader, options.frames_ahead > 0 ? options.frames_ahead : options.tags.FramesToDecodeAhead());
  while (ahead.Next(&frame)) {
    if (!digitiser) {
      summary->fields = frame.field_parity >= 0;
      digitiser = std::make_unique<FrameDigitiser>(options, summary->fields, overlay != nullptr);
    }
    digitiser->Push(frame, &ready);
    if (progress && frame.index % 10 == 0) progress(frame.index + 1);
    if (!hand_on()) return fail(*error);
  }
  if (digitiser) digitiser->Finish(&ready);
  if (!hand_on()) return fail(*error);
  summary->stats = reader.stats();
  summary->full_frame_passes = digitiser ? digitiser->full_frame_passes() : 0;
  summary->searched_share = digitiser ? digitiser->searched_share() : 0.0;
  summary->roi_passes = digitiser ? digitiser->roi_passes() : 0;
  summary->overlapping_left_out = digitiser ? digitiser->overlapping_left_out() : 0;
  summary->found_looking_back = digitiser ? digitiser->found_looking_back() : 0;
  summary->remeasured = digitiser ? digitiser->remeasured() : 0;
  summary->model_fitted = digitiser ? digitiser->model_fitted_rows() : 0;
  summary->model_carried = digitiser ? digitiser->model_carried_rows() : 0;
  const std::string failure = MediaFailure(media, reader, options, summary->detections);
  if (!failure.empty()) return fail(failure);
  if (overlay) {
    std::error_code ec;
    if (!overlay->Close(error)) return fail(*error);
    std::filesystem::rename(overlay_temp, options.overlay_path, ec);
    if (ec) return fail(options.overlay_path + ": " + ec.message());
  }
  summary->warnings = DecodeWarnings(summary->stats);
  return true;
}

bool MakeBlobTrackerOptions(bool bright, double min_contrast, const std::string& names_path,
                            BlobTrackerOptions* options, std::string* error) {
  *options = BlobTrackerOptions{};
  options->blobs.bright = bright;
  options->blobs.min_contrast = min_contrast;
  if (!options->blobs.IsValid(error)) return false;
  std::vector<MarkerPosition> names;
  if (!names_path.empty() && !ReadMarkerPositions(names_path, &names, error)) {
    *error = "--blob-names " + *error;
    return false;
  }
  for (const auto& [name, uv] : names) options->names.push_back({name, uv});
  return true;
}

}  // namespace dltsync
