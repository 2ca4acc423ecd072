#include "dltsync/io/digitised_spool.h"

#include <algorithm>
#include <charconv>
#include <string_view>

namespace dltsync {
namespace {

// Spooled rows are read back in pieces of about this many bytes.
constexpr size_t kReadPieceBytes = 4 << 20;

// frame,time_s,marker,u,v[,...] as the spool holds it; false for anything else.
bool ParseLine(std::string_view line, int* frame, double* time_s, std::string_view* marker, double* u, double* v) {
  std::string_view fields[5];
  for (int i = 0; i < 5; ++i) {
    const size_t comma = line.find(',');
    if (comma == std::string_view::npos && i < 4) return false;
    fields[i] = line.substr(0, comma);
    line = comma == std::string_view::npos ? std::string_view() : line.substr(comma + 1);
  }
  const auto number = [](std::string_view f, auto* x) {
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), *x);
    return ec == std::errc() && end == f.data() + f.size();
  };
  *marker = fields[2];
  return number(fields[0], frame) && number(fields[1], time_s) && number(fields[3], u) && number(fields[4], v) &&
         !marker->empty();
}

}  // namespace

bool DigitisedSpool::Open(const std::vector<std::string>& names, const std::string& header, std::string* error) {
  cameras_.clear();
  cameras_.resize(names.size());
  for (size_t c = 0; c < names.size(); ++c) {
    cameras_[c].extent.name = names[c];
    cameras_[c].csv = std::make_unique<SpoolFile>();
    if (!cameras_[c].csv->Open(error) || !cameras_[c].csv->Write(header, error)) return false;
  }
  return true;
}

bool DigitisedSpool::Append(size_t camera, const std::vector<DigitisedRow>& rows, size_t first_row,
                            const std::string& lines, std::string* error) {
  Camera& cam = cameras_[camera];
  size_t at = cam.csv->size(), pos = 0;
  for (size_t k = first_row; k < rows.size(); ++k) {
    const DigitisedRow& row = rows[k];
    if (cam.frames.empty() || row.frame != cam.frames.back()) {
      if (!cam.frames.empty() && row.frame < cam.frames.back()) {
        *error = cam.extent.name + ": digitised frames out of order (frame " + std::to_string(row.frame) +
                 " after " + std::to_string(cam.frames.back()) + ")";
        return false;
      }
      cam.frames.push_back(row.frame);
      cam.times_s.push_back(row.time_s);
      cam.offsets.push_back(at + pos);
    }
    cam.markers.insert(row.marker);
    const size_t end = lines.find('\n', pos);
    pos = end == std::string::npos ? lines.size() : end + 1;
  }
  return cam.csv->Write(lines, error);
}

bool DigitisedSpool::Finish(size_t camera, std::string* error) {
  Camera& cam = cameras_[camera];
  std::vector<std::pair<int, double>> frames;
  frames.reserve(cam.frames.size());
  for (size_t i = 0; i < cam.frames.size(); ++i) frames.emplace_back(cam.frames[i], cam.times_s[i]);
  DigitisedIssues issues;
  if (!FrameExtent(cam.extent.name, std::move(frames), &cam.extent, &issues, error)) return false;
  cam.extent.tracks.clear();
  for (const std::string& m : cam.markers) cam.extent.tracks.push_back({m, {}});
  return true;
}

bool DigitisedSpool::CopyTo(size_t camera, AtomicFileWriter* out, std::string* error) const {
  return cameras_[camera].csv->CopyTo(out, error);
}

std::vector<double> DigitisedSpool::FrameTimes(size_t camera) const { return cameras_[camera].times_s; }

bool DigitisedSpool::SampleTimesIn(size_t camera, double begin_s, double end_s, double* first_s,
                                   double* last_s) const {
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
  const Camera& cam = cameras_[camera];
  CameraDataBuilder builder;
  bool any = false;
  std::string piece;
  std::string name;
  for (const TimeInterval& interval : MergeIntervals(intervals)) {
    const size_t first = std::lower_bound(cam.times_s.begin(), cam.times_s.end(), interval.begin_s) - cam.times_s.begin();
    const size_t last = std::upper_bound(cam.times_s.begin(), cam.times_s.end(), interval.end_s) - cam.times_s.begin();
    if (first >= last) continue;
    const size_t begin = cam.offsets[first], end = last < cam.offsets.size() ? cam.offsets[last] : cam.csv->size();
    for (size_t at = begin; at < end;) {
      // A piece of whole lines (the end of a frame's rows ends a line).
      if (!cam.csv->ReadAt(at, std::min(kReadPieceBytes, end - at), &piece, error)) return false;
      const size_t whole = at + piece.size() == end ? piece.size() : piece.rfind('\n') + 1;
      if (whole == 0) {
        *error = cam.extent.name + ": a spooled line is longer than " + std::to_string(kReadPieceBytes) + " bytes";
        return false;
      }
      std::string_view text(piece.data(), whole);
      while (!text.empty()) {
        const size_t nl = text.find('\n');
        const std::string_view line = text.substr(0, nl);
        text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
        int frame;
        double time_s, u, v;
        std::string_view marker;
        if (!ParseLine(line, &frame, &time_s, &marker, &u, &v)) {
          *error = cam.extent.name + ": cannot read back a spooled row: " + std::string(line.substr(0, 80));
          return false;
        }
        name.assign(marker);
        if (markers != nullptr && !markers->count(name)) continue;
        builder.Add(frame, time_s, name, u, v);
        any = true;
      }
      at += whole;
    }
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

}  // namespace dltsync
