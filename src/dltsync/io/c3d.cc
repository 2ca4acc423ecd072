#include "dltsync/io/c3d.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <set>

namespace dltsync {
namespace {

constexpr size_t kBlock = 512;

void PutI16(std::string* s, size_t at, std::int16_t v) {
  s->at(at) = static_cast<char>(v & 0xff);
  s->at(at + 1) = static_cast<char>((v >> 8) & 0xff);
}
void PutU16(std::string* s, size_t at, std::uint16_t v) {
  s->at(at) = static_cast<char>(v & 0xff);
  s->at(at + 1) = static_cast<char>((v >> 8) & 0xff);
}
void PutF32(std::string* s, size_t at, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) s->at(at + i) = static_cast<char>((bits >> (8 * i)) & 0xff);
}
void AppendI16(std::string* s, std::int16_t v) {
  s->push_back(static_cast<char>(v & 0xff));
  s->push_back(static_cast<char>((v >> 8) & 0xff));
}
void AppendF32(std::string* s, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

// One parameter-section record builder.
class Parameters {
 public:
  void Group(std::int8_t id, const std::string& name, const std::string& description) {
    Header(name, static_cast<std::int8_t>(-id));
    AppendI16(&out_, static_cast<std::int16_t>(2 + 1 + description.size()));
    Description(description);
  }
  void Int16(std::int8_t group, const std::string& name, std::int16_t value, const std::string& description) {
    std::string data;
    AppendI16(&data, value);
    Record(group, name, 2, {}, data, description);
  }
  void Float(std::int8_t group, const std::string& name, float value, const std::string& description) {
    std::string data;
    AppendF32(&data, value);
    Record(group, name, 4, {}, data, description);
  }
  // A character array of `count` strings of `width` characters (count 0: one string).
  void Chars(std::int8_t group, const std::string& name, const std::vector<std::string>& values, size_t width,
             bool array, const std::string& description) {
    std::string data;
    for (const std::string& v : values) data += (v + std::string(width, ' ')).substr(0, width);
    std::vector<std::uint8_t> dims = {static_cast<std::uint8_t>(width)};
    if (array) dims.push_back(static_cast<std::uint8_t>(values.size()));
    Record(group, name, -1, dims, data, description);
  }
  // Ends the section: the last record's offset is 0.
  std::string Finish() {
    if (last_offset_at_ != std::string::npos) PutI16(&out_, last_offset_at_, 0);
    return out_;
  }

 private:
  void Header(const std::string& name, std::int8_t id) {
    out_.push_back(static_cast<char>(name.size()));
    out_.push_back(static_cast<char>(id));
    out_ += name;
    last_offset_at_ = out_.size();
  }
  void Description(const std::string& d) {
    out_.push_back(static_cast<char>(d.size()));
    out_ += d;
  }
  void Record(std::int8_t group, const std::string& name, std::int8_t type, const std::vector<std::uint8_t>& dims,
              const std::string& data, const std::string& description) {
    Header(name, group);
    AppendI16(&out_, static_cast<std::int16_t>(2 + 1 + 1 + dims.size() + data.size() + 1 + description.size()));
    out_.push_back(static_cast<char>(type));
    out_.push_back(static_cast<char>(dims.size()));
    for (std::uint8_t d : dims) out_.push_back(static_cast<char>(d));
    out_ += data;
    Description(description);
  }
  std::string out_;
  size_t last_offset_at_ = std::string::npos;
};

}  // namespace

bool WriteC3d(const TrajectorySequence& samples, double frame_rate_hz, const std::string& units,
              const std::map<std::string, std::string>& labels, const TextSink& sink, std::string* error) {
  const std::vector<std::string>& markers = samples.markers();
  std::vector<std::string> point_labels;
  size_t label_width = 1;
  for (const auto& m : markers) {
    const auto it = labels.find(m);
    point_labels.push_back(it == labels.end() ? m : it->second);
    label_width = std::max(label_width, point_labels.back().size());
  }
  const size_t frames = samples.frames();
  const auto points = static_cast<std::int16_t>(markers.size());

  // The parameter section first: its length sets where the data starts.
  const auto build = [&](std::int16_t data_start) {
    Parameters p;
    p.Group(1, "POINT", "3D point data");
    p.Int16(1, "USED", points, "number of points");
    p.Float(1, "SCALE", -1.0f, "negative: IEEE floats in the units below");
    p.Float(1, "RATE", static_cast<float>(frame_rate_hz), "frames per second");
    p.Int16(1, "DATA_START", data_start, "first block of the data");
    // An integer while it fits, beyond that a float (c3d.org, "The C3D frame
    // count": every frame is written, however long the recording).
    if (frames <= 32767)
      p.Int16(1, "FRAMES", static_cast<std::int16_t>(frames), "number of frames");
    else
      p.Float(1, "FRAMES", static_cast<float>(frames), "number of frames");
    p.Chars(1, "LABELS", point_labels, label_width, true, "point labels");
    p.Chars(1, "DESCRIPTIONS", markers, std::max<size_t>(1, label_width), true, "dltsync marker names");
    p.Chars(1, "UNITS", {units}, std::max<size_t>(1, units.size()), false, "length units");
    p.Group(2, "ANALOG", "analog data");
    p.Int16(2, "USED", 0, "no analog channels");
    p.Float(2, "RATE", static_cast<float>(frame_rate_hz), "analog rate");
    return p.Finish();
  };
  std::string params = build(0);
  const size_t param_blocks = (4 + params.size() + kBlock - 1) / kBlock;
  const auto data_start = static_cast<std::int16_t>(2 + param_blocks);
  params = build(data_start);

  std::string out(kBlock * (1 + param_blocks), '\0');
  // Header block.
  out[0] = 2;
  out[1] = 0x50;
  PutI16(&out, 2, points);
  PutI16(&out, 4, 0);
  PutI16(&out, 6, 1);
  // The header's last frame is a 16-bit word: 1 to 65535 at most (c3d.org's
  // advice for older readers), the true count is POINT:FRAMES.
  PutU16(&out, 8, static_cast<std::uint16_t>(std::min<size_t>(frames, 65535)));
  PutI16(&out, 10, 10);
  PutF32(&out, 12, -1.0f);
  PutI16(&out, 16, data_start);
  PutI16(&out, 18, 0);
  PutF32(&out, 20, static_cast<float>(frame_rate_hz));
  // Parameter section header and records.
  out[kBlock + 0] = 0x01;
  out[kBlock + 1] = 0x50;
  out[kBlock + 2] = static_cast<char>(param_blocks);
  out[kBlock + 3] = 84;  // Intel: little-endian IEEE floats
  std::memcpy(&out[kBlock + 4], params.data(), params.size());

  // The samples in (time, marker) order, one frame after another: each
  // frame's points where they are, missing ones with residual -1.
  PieceWriter writer(sink);
  writer.text() = std::move(out);
  const bool ok = ForEachFrame(
      samples,
      [&](double, const std::vector<const TrajectorySample*>& row) {
        for (const TrajectorySample* s : row) {
          if (s != nullptr) {
            const auto& p = s->point_in_world;
            AppendF32(&writer.text(), static_cast<float>(p.x()));
            AppendF32(&writer.text(), static_cast<float>(p.y()));
            AppendF32(&writer.text(), static_cast<float>(p.z()));
            AppendF32(&writer.text(), 0.0f);
          } else {
            for (int k = 0; k < 3; ++k) AppendF32(&writer.text(), 0.0f);
            AppendF32(&writer.text(), -1.0f);
          }
        }
        return writer.Flush(error);
      },
      error);
  if (!ok) return false;
  // Zeros to the end of the last 512-byte block.
  const size_t length = writer.handed_on() + writer.text().size();
  writer.text().resize(writer.text().size() + (kBlock - length % kBlock) % kBlock, '\0');
  return writer.Finish(error);
}

}  // namespace dltsync
