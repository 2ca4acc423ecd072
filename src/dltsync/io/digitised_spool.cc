#include "dltsync/io/digitised_spool.h"

#include <algorithm>
#include <cstring>

#include "dltsync/core/check.h"

namespace dltsync {

// One row as spooled: fixed size, its marker an index into the camera's names.
struct DigitisedSpool::Record {
  std::int32_t frame = 0;
  std::int32_t marker = 0;
  std::int32_t hamming = 0;
  float weight = 1.0f;
  double time_s = 0.0;
  double u_px = 0.0;
  double v_px = 0.0;
  double decision_margin = 0.0;
};

namespace {

// Spooled records are read back in pieces of this many.
constexpr size_t kRecordsPerPiece = 1 << 16;
}  // namespace

bool DigitisedSpool::Open(const std::vector<std::string>& names, std::string* error) {
  cameras_.clear();
  cameras_.resize(names.size());
  for (size_t c = 0; c < names.size(); ++c) {
    cameras_[c].extent.name = names[c];
    cameras_[c].records = std::make_unique<SpoolFile>();
    if (!cameras_[c].records->Open(error)) return false;
  }
  return true;
}

bool DigitisedSpool::Append(size_t camera, const std::vector<DetectedRow>& rows, std::string* error) {
  DLTSYNC_CHECK(camera < cameras_.size()) << "camera " << camera << " of " << cameras_.size();
  Camera& cam = cameras_[camera];
  std::vector<Record> records(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const DigitisedRow& row = rows[k].row;
    if (cam.frames.empty() || row.frame != cam.frames.back()) {
      if (!cam.frames.empty() && row.frame < cam.frames.back()) {
        *error = cam.extent.name + ": digitised frames out of order (frame " + std::to_string(row.frame) + " after " +
                 std::to_string(cam.frames.back()) + ")";
        return false;
      }
      cam.frames.push_back(row.frame);
      cam.times_s.push_back(row.time_s);
      cam.first.push_back(cam.count + k);
    }
    const auto [it, added] = cam.marker_index.emplace(row.marker, static_cast<int>(cam.marker_names.size()));
    if (added) cam.marker_names.push_back(row.marker);
    Record& r = records[k];
    r.frame = row.frame;
    r.marker = it->second;
    r.hamming = rows[k].hamming;
    r.time_s = row.time_s;
    r.u_px = row.u_px;
    r.v_px = row.v_px;
    r.weight = static_cast<float>(row.weight);
    r.decision_margin = rows[k].decision_margin;
  }
  // Markers with several rows in a frame, for the user's warning.
  std::vector<std::pair<int, int>> keys;
  for (const Record& r : records) keys.emplace_back(r.frame, r.marker);
  std::sort(keys.begin(), keys.end());
  for (size_t k = 0; k < keys.size();) {
    size_t end = k + 1;
    while (end < keys.size() && keys[end] == keys[k]) ++end;
    if (end - k > 1) cam.repeated.Add(cam.marker_names[keys[k].second], keys[k].first, static_cast<int>(end - k));
    k = end;
  }
  cam.count += records.size();
  return cam.records->Write(std::string(reinterpret_cast<const char*>(records.data()), records.size() * sizeof(Record)),
                            error);
}

bool DigitisedSpool::Clear(size_t camera, std::string* error) {
  Camera& cam = cameras_[camera];
  const std::string name = cam.extent.name;
  cam = Camera{};
  cam.extent.name = name;
  cam.records = std::make_unique<SpoolFile>();
  return cam.records->Open(error);
}

bool DigitisedSpool::Finish(size_t camera, std::string* error) {
  Camera& cam = cameras_[camera];
  std::vector<std::pair<int, double>> frames;
  frames.reserve(cam.frames.size());
  for (size_t i = 0; i < cam.frames.size(); ++i) frames.emplace_back(cam.frames[i], cam.times_s[i]);
  DigitisedIssues issues;
  if (!FrameExtent(cam.extent.name, std::move(frames), &cam.extent, &issues, error)) return false;
  cam.extent.tracks.clear();
  for (const auto& [name, index] : cam.marker_index) cam.extent.tracks.push_back({name, {}});
  return true;
}

bool DigitisedSpool::ReadRecords(size_t camera, size_t first, size_t last,
                                 const std::function<bool(const Record&)>& visit, std::string* error) const {
  const Camera& cam = cameras_[camera];
  std::string piece;
  for (size_t at = first; at < last; at += kRecordsPerPiece) {
    const size_t n = std::min(kRecordsPerPiece, last - at);
    if (!cam.records->ReadAt(at * sizeof(Record), n * sizeof(Record), &piece, error)) return false;
    if (piece.size() != n * sizeof(Record)) {
      *error = cam.extent.name + ": the spool of digitised rows is shorter than what was written to it";
      return false;
    }
    Record r;
    for (size_t k = 0; k < n; ++k) {
      std::memcpy(&r, piece.data() + k * sizeof(Record), sizeof(Record));
      if (!visit(r)) return true;
    }
  }
  return true;
}

bool DigitisedSpool::CopyTo(size_t camera, const TextSink& sink, std::string* error) const {
  const Camera& cam = cameras_[camera];
  PieceWriter out(sink);
  out.text() = DetectedRowsCsvHeader();
  std::vector<DetectedRow> rows(1);
  bool handed_on = true;
  return ReadRecords(
             camera, 0, cam.count,
             [&](const Record& r) {
               rows[0] = {
                   {r.frame, r.time_s, cam.marker_names[r.marker], r.u_px, r.v_px}, r.decision_margin, r.hamming};
               out.text() += FormatDetectedRows(rows);
               return (handed_on = out.Flush(error));
             },
             error) &&
         handed_on && out.Finish(error);
}

std::vector<double> DigitisedSpool::FrameTimes(size_t camera) const { return cameras_[camera].times_s; }

bool DigitisedSpool::SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s, double* last_s) const {
  const std::vector<double>& t = cameras_[camera].times_s;
  const auto from = std::lower_bound(t.begin(), t.end(), begin_s);
  const auto to = std::upper_bound(from, t.end(), end_s);
  if (from == to) return false;
  *first_s = *from;
  *last_s = *(to - 1);
  return true;
}

bool DigitisedSpool::Load(size_t camera, const std::vector<TimeInterval>& intervals,
                          const std::set<std::string>* markers, std::shared_ptr<const CameraData>* out,
                          std::string* error) const {
  DLTSYNC_CHECK(camera < cameras_.size()) << "camera " << camera << " of " << cameras_.size();
  const Camera& cam = cameras_[camera];
  std::vector<char> wanted(cam.marker_names.size(), 1);
  if (markers != nullptr)
    for (size_t m = 0; m < wanted.size(); ++m) wanted[m] = markers->count(cam.marker_names[m]) > 0;
  CameraDataBuilder builder;
  bool any = false;
  for (const TimeInterval& interval : MergeIntervals(intervals)) {
    const size_t first =
        std::lower_bound(cam.times_s.begin(), cam.times_s.end(), interval.begin_s) - cam.times_s.begin();
    const size_t last = std::upper_bound(cam.times_s.begin(), cam.times_s.end(), interval.end_s) - cam.times_s.begin();
    if (first >= last) continue;
    const size_t end = last < cam.first.size() ? cam.first[last] : cam.count;
    if (!ReadRecords(
            camera, cam.first[first], end,
            [&](const Record& r) {
              if (!wanted[r.marker]) return true;
              builder.Add(r.frame, r.time_s, cam.marker_names[r.marker], r.u_px, r.v_px, r.weight);
              any = true;
              return true;
            },
            error))
      return false;
  }
  auto data = std::make_shared<CameraData>();
  if (any) {
    DigitisedIssues issues;
    if (!builder.Finish(cam.extent.name, data.get(), &issues, error)) return false;
  }
  data->name = cam.extent.name;
  data->first_time_s = cam.extent.first_time_s;
  data->last_time_s = cam.extent.last_time_s;
  data->frame_period_s = cam.extent.frame_period_s;
  *out = std::move(data);
  return true;
}

namespace {

// Rows of one frame at a time to the spool; false when frames go backwards.
class FrameBatcher {
 public:
  FrameBatcher(DigitisedSpool* spool, size_t camera) : spool_(spool), camera_(camera) {}
  // Adds row; *out_of_order set (and false returned) when its frame is
  // earlier than one already spooled.
  bool Add(const DigitisedRow& row, bool* out_of_order, std::string* error) {
    if (!rows_.empty() && row.frame != rows_.back().row.frame) {
      if (row.frame < rows_.back().row.frame) {
        *out_of_order = true;
        return false;
      }
      if (!Flush(error)) return false;
    }
    rows_.push_back({row, 0.0, 0});
    return true;
  }
  bool Flush(std::string* error) {
    const bool ok = rows_.empty() || spool_->Append(camera_, rows_, error);
    rows_.clear();
    return ok;
  }

 private:
  DigitisedSpool* spool_;
  size_t camera_;
  std::vector<DetectedRow> rows_;
};

}  // namespace

bool SpoolUvCsv(const std::string& path, const UvCsvOptions& options, size_t camera, DigitisedSpool* spool,
                std::string* error) {
  bool out_of_order = false;
  FrameBatcher batcher(spool, camera);
  const bool streamed = ReadUvCsv(
      path, options, [&](const DigitisedRow& row, std::string* e) { return batcher.Add(row, &out_of_order, e); },
      error);
  if (!streamed && !out_of_order) return false;
  if (out_of_order) {
    // Rows in another order (by marker, say): start the camera again from
    // the whole file, sorted by frame.
    std::vector<DigitisedRow> rows;
    if (!spool->Clear(camera, error) || !ReadUvCsv(path, options, &rows, error)) return false;
    std::stable_sort(rows.begin(), rows.end(),
                     [](const DigitisedRow& a, const DigitisedRow& b) { return a.frame < b.frame; });
    batcher = FrameBatcher(spool, camera);
    for (const DigitisedRow& row : rows)
      if (!batcher.Add(row, &out_of_order, error)) return false;
  }
  if (!batcher.Flush(error)) return false;
  if (!spool->Finish(camera, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace dltsync
