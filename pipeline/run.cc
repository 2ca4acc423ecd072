#include "pipeline/run.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "pipeline/inputs.h"
#include "pipeline/synchronise.h"

namespace dltsync {

bool RunOptions::IsValid(std::string* error) const {
  const size_t n = videos.size();
  if (n < 2) {
    *error = "give at least 2 videos, one per camera";
    return false;
  }
  if (digitise.size() != 1 && digitise.size() != n) {
    *error = "digitising options: one for every video, or one each (" + std::to_string(n) + ")";
    return false;
  }
  for (const DigitiseOptions& d : digitise)
    if (!d.IsValid(error)) return false;
  if (!calib_videos.empty() && (calib_videos.size() != n || !dlt_path.empty())) {
    *error = "--calib-video: give one per camera (" + std::to_string(n) + "), and not with --dlt";
    return false;
  }
  if (!calib_videos.empty() && digitise.front().blobs) {
    *error = "--calib-video digitises AprilTags only: with --blobs, calibrate from the trial videos or give --dlt";
    return false;
  }
  if (object_path.empty() && dlt_path.empty()) {
    *error = "give --object (the calibration object), or --dlt with the cameras' DLTs";
    return false;
  }
  if (!object_path.empty() && !units.empty()) {
    *error = "--units is for --dlt without --object: the object file gives the units";
    return false;
  }
  if (sync.reference < 0 || sync.reference >= static_cast<int>(n)) {
    *error = "--reference " + std::to_string(sync.reference + 1) + ": there are " + std::to_string(n) + " videos";
    return false;
  }
  if (sync.line_time_s.size() > 1 && sync.line_time_s.size() != n) {
    *error = "--line-time: " + std::to_string(sync.line_time_s.size()) + " line times for " + std::to_string(n) +
             " videos; give one for every video, or one each";
    return false;
  }
  return calibration.IsValid(error) && sync.IsValid(error);
}

const DigitiseOptions& RunOptions::DigitiseOptionsFor(size_t video) const {
  return digitise.size() == 1 ? digitise.front() : digitise[video];
}

bool PrepareRun(const RunOptions& options, RunState* state, std::string* error) {
  if (!options.IsValid(error)) return false;
  if (options.object_path.empty()) {
    state->object = CalibrationObject();
    state->object.units = options.units.empty() ? "m" : options.units;
  } else if (!ReadObjectJson(options.object_path, &state->object, error)) {
    return false;
  }
  if (!options.dlt_path.empty() && !LoadDlts(options.dlt_path, options.videos.size(), options.dltdv_heights,
                                             &state->given_dlts, &state->calibration.warnings, error))
    return false;
  return ProbeMedia(options.videos, error) && ProbeMedia(options.calib_videos, error);
}

bool DigitiseVideos(const std::vector<std::string>& videos, const RunOptions& options, const DigitiseProgress& progress,
                    DigitisedSpool* spool, std::vector<DigitiseSummary>* summaries, std::string* error) {
  const size_t n = videos.size();
  summaries->assign(n, {});
  std::vector<std::string> names;
  for (size_t i = 0; i < n; ++i) names.push_back("cam" + std::to_string(i + 1));
  if (!spool->Open(names, error)) return false;
  std::vector<std::string> errors(n);
  std::vector<char> ok(n, 0);
  std::vector<std::atomic<int>> done(n);
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t i = next++; i < n; i = next++) {
      DigitiseOptions o = options.DigitiseOptionsFor(i);
      o.frames_ahead = kFramesAheadSideBySide;
      o.tags.first_search_workers = 1;  // the other video fills the other core
      // The rows as the CSV will hold them (RoundAsWritten).
      std::vector<DetectedRow> rounded;
      const DetectionSink sink = [&, i](const std::vector<DetectedRow>& rows, std::string* e) {
        rounded = rows;
        RoundAsWritten(&rounded);
        return spool->Append(i, rounded, e);
      };
      ok[i] = Digitise(
          videos[i], o, sink, [&, i](int f) { done[i] = f; }, &(*summaries)[i], &errors[i]);
    }
  };
  // The progress every 200 ms, until the last worker ends: it wakes the
  // wait, so that digitising does not end on the next tick (a sleep of
  // 200 ms between looks had run of the gym-like 720p pair take 1.73 s where
  // it had finished in 1.53).
  const unsigned threads = std::max(1u, std::min<unsigned>(2, std::thread::hardware_concurrency()));
  std::mutex mutex;
  std::condition_variable ended;
  unsigned running = threads;
  const auto worker = [&] {
    work();
    const std::lock_guard<std::mutex> lock(mutex);
    --running;
    ended.notify_all();
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (bool all_ended = false; progress && !all_ended;) {
    std::vector<int> frames(n);
    for (size_t i = 0; i < n; ++i) frames[i] = done[i].load();
    progress(frames);
    std::unique_lock<std::mutex> lock(mutex);
    all_ended = ended.wait_for(lock, std::chrono::milliseconds(200), [&] { return running == 0; });
  }
  for (auto& t : pool) t.join();
  for (size_t i = 0; i < n; ++i) {
    if (!ok[i]) {
      *error = errors[i];
      return false;
    }
    if (!spool->Finish(i, error)) {
      *error = videos[i] + ": " + *error;
      return false;
    }
  }
  return true;
}

namespace {

// The DLTs: given, or calibrated from the calibration videos or the trial.
bool CalibrateRun(const RunOptions& options, const DigitiseProgress& progress, RunState* state, std::string* error) {
  if (!options.dlt_path.empty()) {
    state->calibration.dlts = state->given_dlts;
    return true;
  }
  if (!options.calib_videos.empty()) {
    DigitisedSpool calib;
    std::vector<DigitiseSummary> summaries;
    return DigitiseVideos(options.calib_videos, options, progress, &calib, &summaries, error) &&
           CalibrateCameras(state->object, calib, options.calibration, &state->calibration, error);
  }
  return CalibrateCameras(state->object, state->cameras, options.calibration, &state->calibration, error);
}

}  // namespace

bool DigitiseCalibrateSynchronise(const RunOptions& options, const DigitiseProgress& progress, RunState* state,
                                  std::string* error) {
  if (!DigitiseVideos(options.videos, options, progress, &state->cameras, &state->digitised, error) ||
      !CalibrateRun(options, progress, state, error))
    return false;
  state->splines = std::make_unique<TrackSplineCache>(options.sync.splines);
  SyncOptions sync = options.sync;
  sync.spline_cache = state->splines.get();
  return Synchronise(state->cameras, state->calibration.dlts, state->calibration.observations, sync, &state->sync,
                     &state->dlts, error);
}

}  // namespace dltsync
