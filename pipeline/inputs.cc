#include "pipeline/inputs.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "dltsync/dlt/from_opencv_camera.h"
#include "dltsync/io/camera_toml.h"
#include "dltsync/io/dlt_csv.h"
#include "dltsync/io/interop.h"
#include "dltsync/video/video_reader.h"

namespace dltsync {

bool SpoolDigitisedCsvs(const std::vector<std::string>& uv_paths, const UvCsvOptions& options, DigitisedSpool* spool,
                        std::vector<std::string>* warnings, std::string* error) {
  std::vector<std::string> names;
  for (size_t i = 0; i < uv_paths.size(); ++i) names.push_back("cam" + std::to_string(i + 1));
  if (!spool->Open(names, error)) return false;
  for (size_t i = 0; i < uv_paths.size(); ++i)
    if (!SpoolUvCsv(uv_paths[i], options, i, spool, error)) return false;
  const std::vector<std::string> w = RepeatedMarkerWarnings(*spool, uv_paths);
  warnings->insert(warnings->end(), w.begin(), w.end());
  return true;
}

std::vector<std::string> RepeatedMarkerWarnings(const DigitisedSpool& spool, const std::vector<std::string>& what) {
  std::vector<std::string> warnings;
  for (size_t c = 0; c < spool.size(); ++c)
    for (const std::string& line : spool.repeated(c).Lines()) warnings.push_back(what[c] + ": " + line);
  return warnings;
}

namespace {
bool DltsFromCameraToml(const std::string& path, std::vector<Dlt>* dlts, std::vector<std::string>* warnings,
                        std::string* error) {
  std::vector<OpenCvCamera> cameras;
  if (!ReadCameraToml(path, &cameras, error)) return false;
  dlts->clear();
  char buf[256];
  for (const OpenCvCamera& camera : cameras) {
    DistortionFitReport fit;
    dlts->push_back(DltFromOpenCvCamera(camera, &fit));
    if (fit.samples > 0 && fit.rms_px > kDistortionFitWarnPx) {
      std::snprintf(buf, sizeof buf,
                    "%s, camera %s: the DLT's distortion terms match this camera's OpenCV lens model to within "
                    "%.2f px RMS (%.2f px at worst) over the image, so its observations carry that much more error; "
                    "for a lens this strong, undistort its points with its own model first",
                    path.c_str(), camera.name.c_str(), fit.rms_px, fit.max_px);
      warnings->push_back(buf);
    }
  }
  return true;
}
}  // namespace

bool LoadDlts(const std::string& path, size_t expected_cameras, const std::vector<double>& dltdv_heights,
              std::vector<Dlt>* dlts, std::vector<std::string>* warnings, std::string* error) {
  const bool toml = std::filesystem::path(path).extension() == ".toml";
  if (toml && !dltdv_heights.empty()) {
    *error = path + ": --dltdv is for DLT CSVs in DLTdv's convention, not for camera models";
    return false;
  }
  if (toml ? !DltsFromCameraToml(path, dlts, warnings, error) : !ReadDltCsv(path, dlts, error)) return false;
  if (dlts->size() != expected_cameras) {
    *error = path + ": holds " + std::to_string(dlts->size()) + (toml ? " cameras" : " camera columns") + " but " +
             std::to_string(expected_cameras) + " cameras were given";
    return false;
  }
  if (dltdv_heights.empty()) return true;
  if (dltdv_heights.size() != 1 && dltdv_heights.size() != dlts->size()) {
    *error = "--dltdv: give one image height, or one per camera (" + std::to_string(dlts->size()) + ")";
    return false;
  }
  for (size_t c = 0; c < dlts->size(); ++c)
    (*dlts)[c] = DltFromDltdv((*dlts)[c], dltdv_heights.size() == 1 ? dltdv_heights[0] : dltdv_heights[c]);
  return true;
}

bool ProbeMedia(const std::vector<std::string>& media, std::string* error) {
  for (const std::string& m : media) {
    VideoReader reader;
    if (!reader.Open(m, {}, error)) return false;
  }
  return true;
}

bool CheckOutputDirectory(const std::string& dir, bool replace, std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "report.json", ec) && !replace) {
    *error = dir + " already holds a run; use --force to replace it";
    return false;
  }
  // The nearest existing ancestor must be a writable directory.
  fs::path probe = fs::absolute(fs::path(dir), ec);
  while (!probe.empty() && !fs::exists(probe, ec) && probe != probe.parent_path()) probe = probe.parent_path();
  if (!fs::is_directory(probe, ec)) {
    *error = dir + ": cannot create (" + probe.string() + " is not a directory)";
    return false;
  }
  // Tried, not asked (access(2) says yes to root, and no to nothing else).
  std::string temp = (probe / ".dltsync-write-test-XXXXXX").string();
  const int fd = mkstemp(temp.data());
  if (fd < 0) {
    *error = dir + ": cannot write there (" + probe.string() + ": " + std::strerror(errno) + ")";
    return false;
  }
  close(fd);
  unlink(temp.c_str());
  return true;
}

}  // namespace dltsync
