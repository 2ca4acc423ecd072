// Every bad input we know users bring, and what dltsync says to each: one
// table, one test per row. Each row runs the real binary and checks the exit
// status (1: bad input, 2: bad usage, 0: accepted with a warning), that the
// message names the problem, and that no output file was left.
//
// The table in docs/bad_inputs.md is this one, with the messages as printed:
//   DLTSYNC_BAD_INPUT_TABLE=docs/bad_inputs.md build/tests/bad_input_test
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace dltsync {
namespace {

namespace fs = std::filesystem;
const std::string kData = DLTSYNC_TEST_DATA_DIR;
const std::string kCaliscope = kData + "/realdata/caliscope/post_optimization/";
const std::string kSamples = kData + "/../../sample_videos/";

struct BadInput {
  const char* what;                                        // the row's first column
  std::vector<std::pair<std::string, std::string>> files;  // written into the scratch directory
  std::string command;                                     // {D}: scratch directory, {C}: caliscope, {S}: samples
  int status;
  std::string message;  // a part of stderr that says what is wrong
  // Told before any long work: a run or check-genlock that never began to
  // digitise (it says so on stderr when it does).
  bool before_work = false;
};

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kHeader = "frame,time_s,marker,u,v\n";
const std::string kTwoCameraDlt = [] {
  // The first two cameras of the caliscope session's DLT.
  std::stringstream in(Read(kCaliscope + "dlt.csv")), out;
  for (std::string line; std::getline(in, line);) {
    std::stringstream fields(line);
    std::string a, b;
    std::getline(fields, a, ',');
    std::getline(fields, b, ',');
    out << a << "," << b << "\n";
  }
  return out.str();
}();
// The caliscope session's first camera, as both.
const std::string kSameCameraTwiceDlt = [] {
  std::stringstream in(Read(kCaliscope + "dlt.csv")), out;
  for (std::string line; std::getline(in, line);) {
    const std::string first = line.substr(0, line.find(','));
    out << first << "," << first << "\n";
  }
  return out.str();
}();
const std::string kSync2 = "sync --dlt {D}/dlt2.csv --out {D}/out.json --uv {C}cam1_uv.csv --uv ";
const std::string kCalibrate = "calibrate --uv {C}cam1_uv.csv --out {D}/out.csv --object ";
const std::string kRun = "run {S}genlocked/cam1.mp4 {S}genlocked/cam2.mp4 --object {S}genlocked/object.json";
// n points on a 0.1 m grid; with shuffle > 1 (coprime to n), point i is
// given the place of point (i * shuffle) % n: names on other points.
std::string Points(int n, bool coplanar, int shuffle = 1) {
  std::string json = R"({"units": "m", "points": [)";
  for (int i = 0; i < n; ++i) {
    const int j = (i * shuffle) % n;
    json += (i ? "," : "") + std::string(R"({"name": "charuco)") + std::to_string(i) + R"(", "xyz": [)" +
            std::to_string(0.1 * (j % 3)) + "," + std::to_string(0.1 * (j / 3)) + "," +
            (coplanar ? "0" : std::to_string(0.07 * ((j * 7) % 5))) + "]}";
  }
  return json + "]}";
}

const std::vector<BadInput> kBadInputs = {
    {"missing file",
     {},
     "sync --dlt {D}/missing.csv --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv --out {D}/out.json",
     1,
     "missing.csv"},
    {"empty digitised CSV", {{"dlt2.csv", kTwoCameraDlt}, {"empty.csv", ""}}, kSync2 + "{D}/empty.csv", 1, "empty.csv"},
    {"binary file given as a CSV",
     {{"dlt2.csv", kTwoCameraDlt}, {"bin.csv", std::string("\x89PNG\r\n\x1a\n\0\0", 10)}},
     kSync2 + "{D}/bin.csv",
     1,
     "bin.csv"},
    {"wrong header",
     {{"dlt2.csv", kTwoCameraDlt}, {"h.csv", "frame,time,marker,x,y\n0,0,a,1,2\n"}},
     kSync2 + "{D}/h.csv",
     1,
     "header"},
    {"a row cut short",
     {{"dlt2.csv", kTwoCameraDlt}, {"short.csv", kHeader + "0,0.0,tag1,10\n"}},
     kSync2 + "{D}/short.csv",
     1,
     "short.csv:2"},
    {"weight of 0 (a keypoint not found has no row)",
     {{"dlt2.csv", kTwoCameraDlt},
      {"w.csv", "frame,time_s,marker,u,v,weight\n0,0.0,tag1,10,20,0.8\n1,0.02,tag1,11,20,0\n"}},
     kSync2 + "{D}/w.csv",
     1,
     "w.csv:3: weight must be a number in (0, 1], found '0'"},
    {"likelihood above 1 read as the weight",
     {{"dlt2.csv", kTwoCameraDlt}, {"w.csv", "frame,time_s,marker,u,v,likelihood\n0,0.0,tag1,10,20,1.5\n"}},
     kSync2 + "{D}/w.csv --weight-column likelihood",
     1,
     "likelihood must be a number in (0, 1], found '1.5'"},
    {"NaN coordinate",
     {{"dlt2.csv", kTwoCameraDlt}, {"nan.csv", kHeader + "0,0.0,tag1,10,20\n1,0.02,tag1,nan,20\n"}},
     kSync2 + "{D}/nan.csv",
     1,
     "nan.csv:3"},
    {"infinite time",
     {{"dlt2.csv", kTwoCameraDlt}, {"inf.csv", kHeader + "0,inf,tag1,10,20\n"}},
     kSync2 + "{D}/inf.csv",
     1,
     "inf.csv:2"},
    {"times going backwards",
     {{"dlt2.csv", kTwoCameraDlt}, {"back.csv", kHeader + "0,0.04,tag1,10,20\n1,0.02,tag1,11,20\n"}},
     kSync2 + "{D}/back.csv",
     1,
     "back.csv"},
    {"a marker twice in one frame (left out of that frame, with a warning)",
     {{"dlt2.csv", kTwoCameraDlt}},
     kSync2 + "{D}/dup.csv",
     0,
     "rows in frame"},
    {"DLT file of 13 lines",
     {{"dlt13.csv",
       [] {
         std::string text;
         for (int i = 0; i < 13; ++i) text += "1,1\n";
         return text;
       }()}},
     "sync --dlt {D}/dlt13.csv --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv --out {D}/out.json",
     1,
     "found 13"},
    {"DLT coefficient that is text",
     {{"dltx.csv", "1,1\n2,2\nabc,3\n4,4\n5,5\n6,6\n7,7\n8,8\n9,9\n1,1\n2,2\n"}},
     "sync --dlt {D}/dltx.csv --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv --out {D}/out.json",
     1,
     "dltx.csv:3"},
    {"DLT cameras and --uv files that do not match",
     {},
     "sync --dlt {C}dlt.csv --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv --out {D}/out.json",
     1,
     "4 camera columns"},
    {"object file that is not JSON",
     {{"object.json", "name,x,y,z\npole1,0,0,0\n"}},
     kCalibrate + "{D}/object.json",
     1,
     "object.json"},
    {"object with no points",
     {{"object.json", R"({"units": "m", "points": []})"}},
     kCalibrate + "{D}/object.json",
     1,
     "is empty"},
    {"object with too few points",
     {{"object.json", Points(5, false)}},
     kCalibrate + "{D}/object.json",
     1,
     "at least 6"},
    {"coplanar object", {{"object.json", Points(12, true)}}, kCalibrate + "{D}/object.json", 1, "plane"},
    {"object whose points' names are on other points (a calibration no camera fits)",
     {{"object.json", Points(12, false, 7)}},
     kCalibrate + "{D}/object.json",
     1,
     "do not fit one camera"},
    {"object that is not the one filmed (calibrated, with a warning)",
     {{"object.json", Points(12, false)}},
     kCalibrate + "{D}/object.json",
     0,
     "far more than detections have"},
    {"the same DLT given for both cameras",
     {{"same.csv", kSameCameraTwiceDlt}},
     "sync --dlt {D}/same.csv --out {D}/out.json --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv",
     1,
     "cam1 and cam2 see the scene from the same place"},
    {"the same video given twice (run)",
     {},
     "run {S}genlocked/cam1.mp4 {S}genlocked/cam1.mp4 --object {S}genlocked/object.json --out {D}/run",
     1,
     "cam1 and cam2 see the scene from the same place"},
    {"object whose point names the digitised file lacks",
     {{"object.json", R"({"units": "m", "points": [{"name": "pole1", "xyz": [0, 0, 0]}]})"}},
     kCalibrate + "{D}/object.json",
     1,
     "of the object's"},
    {"recordings that do not overlap (cam2 an hour later, --max-offset 1)",
     {{"dlt2.csv", kTwoCameraDlt}},
     kSync2 + "{D}/late.csv --max-offset 1",
     1,
     "overlap"},
    {"report of other cameras given to reconstruct",
     {{"dlt2.csv", kTwoCameraDlt},
      {"report.json", R"({"reference": "cam1", "cameras": [{"name": "cam1", "offset_s": 0, "rate": 1}]})"}},
     "reconstruct --dlt {D}/dlt2.csv --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv --report {D}/report.json --out "
     "{D}/out.csv",
     1,
     "report.json"},
    {"file that is not a video",
     {{"text.mp4", "this is text, not a video"}},
     "detect {D}/text.mp4 --out {D}/out.csv",
     1,
     "text.mp4"},
    {"MP4 cut short (a camera stopped before writing its index)",
     {},
     "detect {D}/cut.mp4 --out {D}/out.csv",
     1,
     "cut short"},
    {"Matroska video cut short (what was decodable is reported)",
     {},
     "detect {D}/cut.mkv --out {D}/out.csv",
     1,
     "truncated"},
    {"video with no markers", {}, "detect {D}/plain.mp4 --out {D}/out.csv", 1, "no tag36h11 marker"},
    {"scene with a number where a name goes (found by fuzzing)",
     {{"scene.json", R"({"background": 3.0, "cameras": [{"name": "cam1"}]})"}},
     "render {D}/scene.json --out {D}/out.json",
     1,
     "wrong type"},
    {"Argus xypts without the images' height (y is measured up)",
     {{"xypts.csv", "pt1_cam_1_x,pt1_cam_1_y\n1,2\n"}},
     "import xypts {D}/xypts.csv --convention argus --fps 50 --out-dir {D}/out",
     2,
     "give --height"},
    {"xypts in an unknown convention",
     {{"xypts.csv", "pt1_cam1_X,pt1_cam1_Y\n1,2\n"}},
     "import xypts {D}/xypts.csv --convention dltdv9 --fps 50 --out-dir {D}/out",
     2,
     "dltdv9"},
    {"DLTdv xypts file numbering a camera 0 (found by fuzzing)",
     {{"xypts.csv", "pt1_cam0_X,pt1_cam0_Y\n1,2\n"}},
     "import xypts {D}/xypts.csv --height 720 --fps 50 --out-dir {D}/out",
     1,
     "numbered 1 to"},
    {"unknown DLT model",
     {},
     "calibrate --object {D}/o.json --uv {D}/u.csv --out {D}/out.csv --model 13",
     2,
     "--model"},
    {"unknown tag family", {}, "detect {S}genlocked/cam1.mp4 --out {D}/out.csv --family tag99h99", 2, "tag99h99"},
    {"blob first-frame positions naming a marker twice",
     {{"names.json", R"({"markers": [{"name": "a", "uv": [1, 2]}, {"name": "a", "uv": [3, 4]}]})"}},
     "detect {S}genlocked/cam1.mp4 --out {D}/out.csv --blobs bright --blob-names {D}/names.json",
     1,
     "given twice"},
    {"blob first-frame positions with one that is not two numbers",
     {{"names.json", R"({"markers": [{"name": "l_wrist", "uv": [1]}]})"}},
     "detect {S}genlocked/cam1.mp4 --out {D}/out.csv --blobs bright --blob-names {D}/names.json",
     1,
     "two numbers"},
    {"video with no blob markers (--blobs on tag plates)",
     {},
     "detect {S}genlocked/cam1.mp4 --out {D}/out.csv --blobs dark",
     1,
     "no dark blob marker"},
    // One rule for every command: an option out of range is bad usage (2).
    {"sync --reference beyond the cameras",
     {{"dlt2.csv", kTwoCameraDlt}},
     kSync2 + "{C}cam2_uv.csv --reference 3",
     2,
     "--reference 3: there are 2 cameras"},
    {"sync --line-time given as the readout (s a frame, not s a row)",
     {{"dlt2.csv", kTwoCameraDlt}},
     kSync2 + "{C}cam2_uv.csv --line-time 0.015",
     2,
     "expected line times under 0.001 s a row, each in seconds a row, as a readout over its rows (R/ROWS"},
    {"sync --line-time a readout over no rows",
     {{"dlt2.csv", kTwoCameraDlt}},
     kSync2 + "{C}cam2_uv.csv --line-time 0.03/0",
     2,
     "as a readout over its rows (R/ROWS, R in s, e.g. 0.03/1080)"},
    {"sync --line-time a readout over too few rows (5 ms a row)",
     {{"dlt2.csv", kTwoCameraDlt}},
     kSync2 + "{C}cam2_uv.csv --line-time 0.5/100",
     2,
     "expected line times under 0.001 s a row"},
    {"sync --line-time for more cameras than given",
     {{"dlt2.csv", kTwoCameraDlt}},
     kSync2 + "{C}cam2_uv.csv --line-time 0,0,0",
     2,
     "--line-time: 3 line times for 2 cameras"},
    {"sync --line-time whose readout is longer than a frame",
     {{"dlt2.csv", kTwoCameraDlt}},
     kSync2 + "{C}cam2_uv.csv --line-time 0,9e-4",
     1,
     "give the line time in seconds per row"},
    {"run --reference beyond the videos",
     {},
     kRun + " --out {D}/run --reference 3",
     2,
     "--reference 3: there are 2 videos",
     true},
    {"check-genlock --reference 0",
     {},
     "check-genlock {S}genlocked/cam1.mp4 {S}genlocked/cam2.mp4 --object "
     "{S}genlocked/object.json --reference 0",
     2,
     "--reference 0",
     true},
    {"calibrate --frames backwards", {}, kCalibrate + "{S}genlocked/object.json --frames 5:2", 2, "--frames"},
    {"run --calib-frames backwards", {}, kRun + " --out {D}/run --calib-frames 5:2", 2, "--calib-frames", true},
    {"run --tolerance below 0", {}, kRun + " --out {D}/run --tolerance -1", 2, "--tolerance", true},
    {"run with neither --object nor --dlt",
     {},
     "run {S}genlocked/cam1.mp4 {S}genlocked/cam2.mp4 --out {D}/run",
     2,
     "give --object (the calibration object), or --dlt",
     true},
    {"run --units beside --object", {}, kRun + " --out {D}/run --units mm", 2, "--units is for --dlt", true},
    {"run --quad-decimate below 1 (detect's options, one definition)",
     {},
     kRun + " --out {D}/run --quad-decimate 0.5",
     2,
     "--quad-decimate",
     true},
    {"reconstruct to an unknown format",
     {},
     "reconstruct --dlt {C}dlt.csv --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv "
     "--report {D}/r.json --out {D}/out.txt",
     2,
     "out.txt"},
    {"marker set with a segment naming no marker or label",
     {{"markers.json", R"({"tag100": "l_wrist", "tag101": "l_elbow", "segments": [["l_wrist", "l_knee"]]})"}},
     "reconstruct --dlt {C}dlt.csv --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv "
     "--report {D}/r.json --out {D}/out.trc --markers {D}/markers.json",
     1,
     "segment end \"l_knee\" is neither a marker nor a label"},
    {"marker set whose segments are not pairs",
     {{"markers.json", R"({"tag100": "l_wrist", "segments": ["l_wrist"]})"}},
     "reconstruct --dlt {C}dlt.csv --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv "
     "--report {D}/r.json --out {D}/out.trc --markers {D}/markers.json",
     1,
     "list of pairs of labels"},
    {"detect --quad-decimate below 1",
     {},
     "detect {S}genlocked/cam1.mp4 --out {D}/out.csv --quad-decimate 0.5",
     2,
     "--quad-decimate"},
    {"camera model TOML that is not TOML",
     {{"Calib.toml", "[cam_01\nname = 1\n"}},
     "sync --dlt {D}/Calib.toml --out {D}/out.json --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv",
     1,
     "Calib.toml: not a TOML file that can be read"},
    {"camera model TOML with a camera lacking its translation",
     {{"Calib.toml",
       "[cam_01]\nsize = [10, 10]\nmatrix = [[1,0,5],[0,1,5],[0,0,1]]\ndistortions = [0,0,0,0]\nrotation = [0,0,0]\n"}},
     "sync --dlt {D}/Calib.toml --out {D}/out.json --uv {C}cam1_uv.csv --uv {C}cam2_uv.csv",
     1,
     "camera cam_01: missing or malformed 'translation'"},
    {"tags --ids backwards", {}, "tags --ids 5:2 --size-mm 50 --out {D}/out.svg", 2, "--ids"},
    {"tags --out neither PDF nor SVG", {}, "tags --ids 0:3 --size-mm 50 --out {D}/out.png", 2, "write .pdf"},
    {"import xypts --height that is not a number",
     {{"xypts.csv", "pt1_cam1_X,pt1_cam1_Y\n1,2\n"}},
     "import xypts {D}/xypts.csv --height tall --fps 50 --out-dir {D}/out",
     2,
     "--height"},
    {"render --frames below 0", {}, "render {S}genlocked.json --out {D}/out --frames -1", 2, "--frames"},
    // Every input opened and parsed before the first frame is decoded.
    {"run with a missing video",
     {},
     "run {S}genlocked/cam1.mp4 {D}/missing.mp4 --object {S}genlocked/object.json "
     "--out {D}/run",
     1,
     "missing.mp4",
     true},
    {"run with a DLT file of 10 lines",
     {{"dlt10.csv", "1,1\n2,2\n3,3\n4,4\n5,5\n6,6\n7,7\n8,8\n9,9\n1,1\n"}},
     kRun + " --out {D}/run --dlt {D}/dlt10.csv",
     1,
     "dlt10.csv",
     true},
    {"run into a directory under a regular file", {{"a_file", "x"}}, kRun + " --out {D}/a_file/run", 1, "a_file", true},
    {"run with an object file that is not JSON",
     {{"object.json", "name,x,y,z\n"}},
     "run {S}genlocked/cam1.mp4 {S}genlocked/cam2.mp4 --object {D}/object.json --out {D}/run",
     1,
     "object.json",
     true},
};

class BadInputs : public ::testing::TestWithParam<size_t> {};

std::string Expand(std::string s, const fs::path& dir) {
  for (const auto& [key, value] :
       {std::pair<std::string, std::string>{"{D}", dir.string()}, {"{C}", kCaliscope}, {"{S}", kSamples}})
    for (size_t at; (at = s.find(key)) != std::string::npos;) s.replace(at, key.size(), value);
  return s;
}

TEST_P(BadInputs, ExitStatusAndMessage) {
  const BadInput& c = kBadInputs[GetParam()];
  const fs::path dir = fs::temp_directory_path() / ("dltsync_bad_input_" + std::to_string(GetParam()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [name, content] : c.files) std::ofstream(dir / name, std::ios::binary) << content;
  // Inputs built from the shipped data.
  {
    std::string dup = Read(kCaliscope + "cam2_uv.csv");
    const size_t second_line = dup.find('\n') + 1, third_line = dup.find('\n', second_line) + 1;
    dup.insert(third_line, dup.substr(second_line, third_line - second_line));  // row 2 again
    std::ofstream(dir / "dup.csv") << dup;
    std::stringstream in(Read(kCaliscope + "cam2_uv.csv"));
    std::ofstream late(dir / "late.csv");
    std::string line;
    std::getline(in, line);
    late << line << "\n";
    while (std::getline(in, line)) {  // frame,time_s,... with time_s + 3600
      const size_t a = line.find(','), b = line.find(',', a + 1);
      late << line.substr(0, a + 1) << std::stod(line.substr(a + 1, b - a - 1)) + 3600.0 << line.substr(b) << "\n";
    }
    const std::string video = Read(kSamples + "genlocked/cam1.mp4");
    std::ofstream(dir / "cut.mp4", std::ios::binary) << video.substr(0, video.size() / 2);
    fs::copy_file(kData + "/../../fuzz/corpus/video/tiny_h264.mp4", dir / "plain.mp4");
    const std::string mkv = Read(kData + "/../../fuzz/corpus/video/tiny_ffv1_interlaced.mkv");
    std::ofstream(dir / "cut.mkv", std::ios::binary) << mkv.substr(0, mkv.size() * 2 / 5);
  }
  const std::string command = Expand(c.command, dir);
  const int raw = std::system((std::string(DLTSYNC_BINARY) + " " + command + " > " + (dir / "stdout.txt").string() +
                               " 2> " + (dir / "stderr.txt").string())
                                  .c_str());
  const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::string err = Read(dir / "stderr.txt");
  EXPECT_EQ(status, c.status) << command << "\n" << err;
  EXPECT_NE(err.find(Expand(c.message, dir)), std::string::npos) << command << "\n" << err;
  if (c.status != 0) {
    for (const char* out : {"out.json", "out.csv", "run"}) EXPECT_FALSE(fs::exists(dir / out)) << out;
  }
  if (c.before_work) {
    EXPECT_EQ(err.find("digitising"), std::string::npos) << "told only after digitising: " << err;
  }
  if (const char* table = std::getenv("DLTSYNC_BAD_INPUT_TABLE")) {
    // One Markdown row: what, the command, the exit status, the message
    // (the line that holds what the row expects).
    const size_t expected_at = err.find(Expand(c.message, dir));
    const size_t line_start = err.rfind('\n', expected_at) == std::string::npos ? 0 : err.rfind('\n', expected_at) + 1;
    std::string shown = err.substr(line_start, err.find('\n', expected_at) - line_start);
    for (size_t at; (at = shown.find(dir.string())) != std::string::npos;) shown.replace(at, dir.string().size(), ".");
    for (size_t at; (at = shown.find(kCaliscope)) != std::string::npos;) shown.replace(at, kCaliscope.size(), "");
    for (size_t at; (at = shown.find('|')) != std::string::npos;) shown.replace(at, 1, "/");
    std::ofstream(table, std::ios::app) << "| " << c.what << " | " << status << " | " << shown << " |\n";
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Table, BadInputs, ::testing::Range<size_t>(0, kBadInputs.size()));

}  // namespace
}  // namespace dltsync
