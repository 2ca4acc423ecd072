// The C3D file read back byte by byte against the format's spec (c3d.org
// User Guide): header words, the parameter section walked record by record,
// and the float data at DATA_START.
#include "dltsync/io/c3d.h"

#include <gtest/gtest.h>

#include <cstring>
#include <map>

namespace dltsync {
namespace {

std::int16_t I16(const std::string& s, size_t at) {
  return static_cast<std::int16_t>(static_cast<std::uint8_t>(s[at]) | (static_cast<std::uint8_t>(s[at + 1]) << 8));
}
float F32(const std::string& s, size_t at) {
  std::uint32_t bits = 0;
  for (int i = 0; i < 4; ++i) bits |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(s[at + i])) << (8 * i);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

struct Param {
  int type = 0;
  std::vector<int> dims;
  std::string data;
};

// GROUP:NAME -> parameter, by walking the records as a reader must.
std::map<std::string, Param> ReadParameters(const std::string& file) {
  const size_t start = (static_cast<std::uint8_t>(file[0]) - 1) * 512;
  EXPECT_EQ(static_cast<std::uint8_t>(file[start + 1]), 0x50);
  EXPECT_EQ(static_cast<std::uint8_t>(file[start + 3]), 84);  // Intel
  std::map<int, std::string> groups;
  std::vector<std::tuple<int, std::string, Param>> params;
  size_t at = start + 4;
  for (int guard = 0; guard < 1000; ++guard) {
    const int name_len = std::abs(static_cast<std::int8_t>(file[at]));
    const int id = static_cast<std::int8_t>(file[at + 1]);
    const std::string name = file.substr(at + 2, name_len);
    const size_t offset_at = at + 2 + name_len;
    const std::int16_t next = I16(file, offset_at);
    if (id < 0) {
      groups[-id] = name;
    } else {
      Param p;
      p.type = static_cast<std::int8_t>(file[offset_at + 2]);
      const int ndims = static_cast<std::uint8_t>(file[offset_at + 3]);
      size_t size = std::abs(p.type);
      for (int d = 0; d < ndims; ++d) {
        p.dims.push_back(static_cast<std::uint8_t>(file[offset_at + 4 + d]));
        size *= p.dims.back();
      }
      p.data = file.substr(offset_at + 4 + ndims, size);
      params.emplace_back(id, name, p);
    }
    if (next == 0) break;
    at = offset_at + next;
  }
  std::map<std::string, Param> out;
  for (auto& [id, name, p] : params) out[groups[id] + ":" + name] = p;
  return out;
}

// The whole file at 50 Hz in metres, as one string.
std::string C3dOf(const std::vector<TrajectorySample>& samples, const std::map<std::string, std::string>& labels) {
  std::string file, error;
  EXPECT_TRUE(WriteC3d(TrajectoriesInMemory(samples), 50.0, "m", labels, CollectInto(&file), &error)) << error;
  return file;
}

TEST(WriteC3d, ReadsBackAgainstTheSpec) {
  std::vector<TrajectorySample> samples = {{0.00, "tag100", {1.0, 2.0, 3.0}, 0.001, 2},
                                           {0.00, "tag101", {4.0, 5.0, 6.0}, 0.001, 2},
                                           {0.02, "tag101", {4.5, 5.5, 6.5}, 0.002, 2}};
  const std::string file = C3dOf(samples, {{"tag100", "l_wrist"}});
  ASSERT_EQ(file.size() % 512, 0u);
  // Header block.
  EXPECT_EQ(file[0], 2);
  EXPECT_EQ(static_cast<std::uint8_t>(file[1]), 0x50);
  EXPECT_EQ(I16(file, 2), 2);      // points
  EXPECT_EQ(I16(file, 6), 1);      // first frame
  EXPECT_EQ(I16(file, 8), 2);      // last frame
  EXPECT_LT(F32(file, 12), 0.0f);  // float data
  EXPECT_FLOAT_EQ(F32(file, 20), 50.0f);
  const auto params = ReadParameters(file);
  ASSERT_TRUE(params.count("POINT:LABELS"));
  const Param& labels = params.at("POINT:LABELS");
  EXPECT_EQ(labels.type, -1);
  ASSERT_EQ(labels.dims.size(), 2u);
  EXPECT_EQ(labels.dims[1], 2);
  EXPECT_EQ(labels.data.substr(0, labels.dims[0]), "l_wrist");
  EXPECT_EQ(labels.data.substr(labels.dims[0], 6), "tag101");
  EXPECT_LT(F32(params.at("POINT:SCALE").data, 0), 0.0f);
  EXPECT_FLOAT_EQ(F32(params.at("POINT:RATE").data, 0), 50.0f);
  EXPECT_EQ(params.at("POINT:UNITS").data, "m");
  EXPECT_EQ(I16(params.at("POINT:USED").data, 0), 2);
  EXPECT_EQ(I16(params.at("POINT:FRAMES").data, 0), 2);
  const int data_start = I16(params.at("POINT:DATA_START").data, 0);
  EXPECT_EQ(data_start, I16(file, 16));
  // Frame 1: both points; frame 2: tag100 missing (residual -1), tag101 moved.
  const size_t d = (data_start - 1) * 512;
  EXPECT_FLOAT_EQ(F32(file, d + 0), 1.0f);
  EXPECT_FLOAT_EQ(F32(file, d + 8), 3.0f);
  EXPECT_FLOAT_EQ(F32(file, d + 12), 0.0f);
  EXPECT_FLOAT_EQ(F32(file, d + 16), 4.0f);
  EXPECT_FLOAT_EQ(F32(file, d + 32 + 12), -1.0f);
  EXPECT_FLOAT_EQ(F32(file, d + 48 + 4), 5.5f);
}

// A long recording (40,000 frames: 13 min at 50 fps) keeps every frame: the
// count beyond 32767 is POINT:FRAMES as a float, the header's 16-bit last
// frame holds it unsigned (c3d.org, "The C3D frame count").
TEST(WriteC3d, EveryFrameOfALongRecordingIsWritten) {
  constexpr int kFrames = 40000;
  std::vector<TrajectorySample> samples;
  for (int f = 0; f < kFrames; ++f) samples.push_back({f * 0.02, "tag100", {f * 1e-3, 0.0, 1.0}, 0.001, 2});
  const std::string file = C3dOf(samples, {});
  const auto params = ReadParameters(file);
  const Param& frames = params.at("POINT:FRAMES");
  EXPECT_EQ(frames.type, 4);
  EXPECT_FLOAT_EQ(F32(frames.data, 0), static_cast<float>(kFrames));
  EXPECT_EQ(static_cast<std::uint16_t>(I16(file, 8)), kFrames);
  const size_t d = (I16(params.at("POINT:DATA_START").data, 0) - 1) * 512;
  ASSERT_GE(file.size(), d + kFrames * 16u);
  EXPECT_FLOAT_EQ(F32(file, d + (kFrames - 1) * 16u), (kFrames - 1) * 1e-3f);
  EXPECT_FLOAT_EQ(F32(file, d + (kFrames - 1) * 16u + 12), 0.0f);  // present
}

}  // namespace
}  // namespace dltsync
