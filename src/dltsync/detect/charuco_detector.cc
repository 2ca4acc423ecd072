#include "dltsync/detect/charuco_detector.h"

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace dltsync {
namespace {

bool DictionaryByName(const std::string& name, cv::aruco::PREDEFINED_DICTIONARY_NAME* out) {
  static const std::pair<const char*, cv::aruco::PREDEFINED_DICTIONARY_NAME> kNames[] = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
      {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
      {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
      {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
      {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  for (const auto& [n, d] : kNames)
    if (name == n) {
      *out = d;
      return true;
    }
  return false;
}

}  // namespace

bool CharucoBoardSpec::Parse(const std::string& text, CharucoBoardSpec* spec, std::string* error) {
  *spec = CharucoBoardSpec{};
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
  const auto bad = [&] {
    *error = "'" + text + "': expected COLSxROWS:SQUARE_M:MARKER_M:DICT[:inverted]";
    return false;
  };
  if (parts.size() < 4 || parts.size() > 5) return bad();
  const size_t x = parts[0].find('x');
  if (x == std::string::npos) return bad();
  try {
    spec->squares_x = std::stoi(parts[0].substr(0, x));
    spec->squares_y = std::stoi(parts[0].substr(x + 1));
    spec->square_m = std::stod(parts[1]);
    spec->marker_m = std::stod(parts[2]);
  } catch (const std::exception&) {
    return bad();
  }
  spec->dictionary = parts[3];
  spec->inverted = parts.size() == 5 && parts[4] == "inverted";
  cv::aruco::PREDEFINED_DICTIONARY_NAME d;
  if (spec->squares_x < 2 || spec->squares_y < 2 || !(spec->marker_m > 0) || !(spec->square_m > spec->marker_m) ||
      !DictionaryByName(spec->dictionary, &d) || (parts.size() == 5 && !spec->inverted))
    return bad();
  return true;
}

struct CharucoDetector::Impl {
  CharucoBoardSpec spec;
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::CharucoBoard> board;
  cv::Ptr<cv::aruco::DetectorParameters> parameters;
};

CharucoDetector::CharucoDetector(const CharucoBoardSpec& spec) : impl_(std::make_unique<Impl>()) {
  impl_->spec = spec;
  cv::aruco::PREDEFINED_DICTIONARY_NAME d;
  if (!DictionaryByName(spec.dictionary, &d)) return;
  impl_->dictionary = cv::aruco::getPredefinedDictionary(d);
  impl_->parameters = cv::aruco::DetectorParameters::create();
  impl_->parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  if (spec.squares_x > 0)
    impl_->board = cv::aruco::CharucoBoard::create(spec.squares_x, spec.squares_y, static_cast<float>(spec.square_m),
                                                   static_cast<float>(spec.marker_m), impl_->dictionary);
}

CharucoDetector::~CharucoDetector() = default;
bool CharucoDetector::ok() const { return !impl_->dictionary.empty(); }

std::vector<ArucoPoint> CharucoDetector::Detect(const GrayView& view) const {
  std::vector<ArucoPoint> out;
  if (!ok()) return out;
  // A header on the caller's buffer; inverted boards need a copy.
  cv::Mat image(view.height, view.width, CV_8UC1, const_cast<std::uint8_t*>(view.data), view.stride_bytes);
  cv::Mat work = image;
  if (impl_->spec.inverted) cv::bitwise_not(image, work);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(work, impl_->dictionary, corners, ids, impl_->parameters);
  for (size_t i = 0; i < ids.size(); ++i) {
    Eigen::Vector2d c(0, 0);
    for (const auto& p : corners[i]) c += Eigen::Vector2d(p.x, p.y) / 4.0;
    out.push_back({"aruco" + std::to_string(ids[i]), c});
  }
  if (!impl_->board.empty() && !ids.empty()) {
    std::vector<cv::Point2f> charuco_corners;
    std::vector<int> charuco_ids;
    cv::aruco::interpolateCornersCharuco(corners, ids, work, impl_->board, charuco_corners, charuco_ids);
    // interpolateCornersCharuco's own refinement lands half a pixel off on a
    // drawn board (150.0 where the saddle is at 149.5); cornerSubPix on its
    // estimates finds the saddle itself.
    if (!charuco_corners.empty())
      cv::cornerSubPix(work, charuco_corners, cv::Size(4, 4), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.001));
    for (size_t i = 0; i < charuco_ids.size(); ++i)
      out.push_back({"charuco" + std::to_string(charuco_ids[i]), {charuco_corners[i].x, charuco_corners[i].y}});
  }
  return out;
}

}  // namespace dltsync
