#include "pipeline/cli/options.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>

#include "dltsync/io/text_table.h"

namespace dltsync {

namespace {

// "X" or "X1,X2,..." of finite numbers that `accept` takes.
template <typename Accept>
bool ParseNumbers(const std::string& text, Accept accept, std::vector<double>* numbers) {
  numbers->clear();
  std::stringstream ss(text);
  std::string field;
  while (std::getline(ss, field, ',')) {
    double x;
    if (!ParseFiniteDouble(field, &x) || !accept(x)) return false;
    numbers->push_back(x);
  }
  return !numbers->empty();
}

}  // namespace

bool ParseHeights(const std::string& text, std::vector<double>* heights) {
  return ParseNumbers(
      text, [](double h) { return h > 0; }, heights);
}

bool ParseLineTimes(const std::string& text, std::vector<double>* line_times_s) {
  line_times_s->clear();
  std::stringstream ss(text);
  std::string field;
  while (std::getline(ss, field, ',')) {
    if (field == "free") {
      line_times_s->push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    // L in s a row, or R/ROWS: a readout of R s over ROWS rows. Either way
    // the line time is under 1 ms a row (a readout given as L is caught).
    const size_t slash = field.find('/');
    int rows = 1;
    if (slash != std::string::npos && !(ParseInt(field.substr(slash + 1), &rows) && rows > 0)) return false;
    std::vector<double> readout;
    if (!ParseNumbers(
            field.substr(0, slash), [rows](double r) { return std::abs(r / rows) < 1e-3; }, &readout))
      return false;
    line_times_s->push_back(readout[0] / rows);
  }
  return !line_times_s->empty();
}

bool ParseFrameRange(const std::string& text, int* first, int* last) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return false;
  return ParseInt(text.substr(0, colon), first) && ParseInt(text.substr(colon + 1), last) && *first >= 0 &&
         *first <= *last;
}

int Fail(const std::string& command, const std::string& message, int status) {
  std::cerr << "dltsync " << command << ": " << message << "\n";
  return status;
}

namespace {
CLI::Validator NumberCheck(const char* name, bool (*ok)(double), const char* expected) {
  return CLI::Validator(
      [ok, expected](std::string& text) {
        double value = 0.0;
        std::size_t used = 0;
        try {
          value = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != text.size() || !std::isfinite(value)) return "expected a number, found '" + text + "'";
        return ok(value) ? std::string() : std::string(expected) + ", found " + text;
      },
      name);
}
}  // namespace

const CLI::Validator kPositive = NumberCheck(
    "POSITIVE", [](double x) { return x > 0.0; }, "must be above 0");
const CLI::Validator kNonNegative = NumberCheck(
    "NONNEGATIVE", [](double x) { return x >= 0.0; }, "must be 0 or more");

std::string CameraSummaryLine(const CameraSync& c, const std::string& periods, bool free_rate,
                              bool interval_includes_calibration, const std::string& units) {
  char buf[256];
  if (!c.note.empty()) {
    std::string line = c.name + ": offset undetermined: " + c.note;
    if (c.candidates.size() > 1) {
      line += "; candidates, best first:";
      for (size_t k = 0; k < c.candidates.size(); ++k) {
        std::snprintf(buf, sizeof buf, "%s %+.3f ms (R %.4g%s%s)", k ? "," : "", c.candidates[k].offset_s * 1e3,
                      c.candidates[k].global_rms_distance, units.empty() ? "" : " ", units.c_str());
        line += buf;
      }
    }
    return line;
  }
  std::snprintf(buf, sizeof buf, "%s: offset %+.3f ms = %+.4f %s, 95%% interval [%+.3f, %+.3f] ms%s", c.name.c_str(),
                c.offset_s * 1e3, c.offset_s / c.frame_period_s, periods.c_str(), c.ci95_s[0] * 1e3, c.ci95_s[1] * 1e3,
                interval_includes_calibration ? " (calibration included)" : "");
  std::string line = buf;
  if (free_rate && std::isfinite(c.rate_ci95[0])) {
    std::snprintf(buf, sizeof buf, "; rate %.7f (%+.1f ppm, 95%% interval [%+.1f, %+.1f] ppm)", c.rate,
                  (c.rate - 1.0) * 1e6, (c.rate_ci95[0] - 1.0) * 1e6, (c.rate_ci95[1] - 1.0) * 1e6);
    line += buf;
  } else if (free_rate) {
    std::snprintf(buf, sizeof buf, "; rate %.7f (%+.1f ppm; its interval could not be measured)", c.rate,
                  (c.rate - 1.0) * 1e6);
    line += buf;
  }
  return line;
}

std::string LineTimeSummaryLine(const CameraSync& c) {
  if (!c.line_time_estimated) return "";
  char buf[256];
  if (!c.line_time_note.empty()) {
    std::snprintf(buf, sizeof buf, "%s: line time undetermined (best fit %.3f us a row): ", c.name.c_str(),
                  c.line_time_s * 1e6);
    return buf + c.line_time_note;
  }
  if (!std::isfinite(c.line_time_ci95[0])) {
    std::snprintf(buf, sizeof buf, "%s: line time %.3f us a row (its interval could not be measured)", c.name.c_str(),
                  c.line_time_s * 1e6);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%s: line time %.3f us a row, 95%% interval [%.3f, %.3f] us", c.name.c_str(),
                c.line_time_s * 1e6, c.line_time_ci95[0] * 1e6, c.line_time_ci95[1] * 1e6);
  return buf;
}

std::string RefinementSummaryLine(const CalibrationRefinementReport& r, const std::string& units) {
  if (!r.tried) return "";
  if (!r.used) return "calibration not refined: " + r.reason;
  char buf[384];
  // Three significant digits: the refinement is kept for a change that
  // four decimals of a metre would not show.
  if (r.prior_sigma_px > 0.0)
    std::snprintf(buf, sizeof buf,
                  "calibration refined with the timing, the given DLTs as the prior (%.3g px): held-out moving "
                  "markers reprojected %.3g -> %.3g px (the interval's calibration share from the refined DLTs' "
                  "uncertainty)",
                  r.prior_sigma_px, r.held_out_before, r.held_out_after);
  else
    std::snprintf(buf, sizeof buf,
                  "calibration refined with the timing: DLT error %.3g -> %.3g %s, held out %.3g -> %.3g %s (the "
                  "interval's calibration share from the refined DLTs' uncertainty)",
                  r.dlt_error_before, r.dlt_error_after, units.c_str(), r.held_out_before, r.held_out_after,
                  units.c_str());
  return buf;
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
}

void AddSyncOptions(CLI::App* app, SyncOptions* o) {
  app->add_option(
         "--max-offset", o->max_offset_s,
         "bound on |offset| of every camera, s (default: all offsets with half of the shorter recording overlapping)")
      ->check(kPositive);
  app->add_option_function<std::string>(
         "--rate", [o](const std::string& word) { o->free_rate = word == "free"; },
         "fixed: clocks run at the same rate; free: estimate each camera's rate")
      ->check(CLI::IsMember({"fixed", "free"}))
      ->default_str("fixed");
  app->add_option("--tolerance", o->tolerance_s, "genlock tolerance, s")->check(kNonNegative)->default_val(0.0005);
  app->add_option_function<int>(
         "--reference", [o](int n) { o->reference = n - 1; }, "reference camera, 1-based")
      ->default_str("1");
  app->add_option_function<std::string>(
         "--line-time", [o](const std::string& text) { ParseLineTimes(text, &o->line_time_s); },
         "rolling shutter: each camera's line time, s a row (0 for a global shutter; R/ROWS for a readout of R s "
         "over ROWS rows, e.g. 0.03/1080; free to estimate it), one for every camera or one each: an observation at "
         "row v is then taken line time * v after its frame's stamp (see the README)")
      ->check(
          [](const std::string& text) {
            std::vector<double> l;
            return ParseLineTimes(text, &l)
                       ? std::string()
                       : "expected line times under 0.001 s a row, each in seconds a row, as a readout over its "
                         "rows (R/ROWS, R in s, e.g. 0.03/1080) or free; one for every camera or one each "
                         "(L1,L2,...)";
          },
          "LINE_TIMES")
      ->type_name("L|R/ROWS|free[,...]")
      ->default_str("0");
  app->add_option("--sync-span", o->sync_span_s,
                  "s of the reference recording the sync searches: a longer one in 6 windows spread over it, and its "
                  "clocks then from windows of a sixth of this covering it, so that memory does not grow with the "
                  "recording")
      ->check(kPositive)
      ->default_val(60);
  app->add_option_function<std::string>(
         "--refine-calibration",
         [o](const std::string& word) {
           o->refine_calibration = word == "on"    ? SyncOptions::Refinement::kOn
                                   : word == "off" ? SyncOptions::Refinement::kOff
                                                   : SyncOptions::Refinement::kAuto;
         },
         "on: refine every DLT jointly with the timing from the moving markers, the world frame held by the control "
         "points or, without them, by the given DLTs (--dlt-prior-px); kept unless it raises the held-out error "
         "(of the control points, else of the moving markers) beyond that check's noise; see the README; auto: "
         "only where a DLT has distortion terms (12 or 16 parameters) or a line time is free; off: the DLTs as "
         "given")
      ->check(CLI::IsMember({"on", "off", "auto"}))
      ->type_name("auto|on|off")
      ->default_str("auto");
  app->add_option("--survey-sigma", o->survey_sigma,
                  "the control points' survey uncertainty, object units (weights them in the refinement)")
      ->check(kPositive)
      ->default_val(0.0005);
  app->add_option("--dlt-prior-px", o->dlt_prior_px,
                  "without control points, how far the refinement may move the given DLTs' images of the moving "
                  "markers' places, px per coordinate (their prior)")
      ->check(kPositive)
      ->default_val(1.0);
}

void AddDltModelOption(CLI::App* app, int* parameters) {
  app->add_option_function<std::string>(
         "--model", [parameters](const std::string& word) { *parameters = word == "auto" ? 0 : std::stoi(word); },
         "DLT model: 11, 12 (one radial distortion term), 16 (three radial, two decentering), or auto (per camera, "
         "the one that predicts held-out control points best)")
      ->check(CLI::IsMember({"11", "12", "16", "auto"}))
      ->type_name("11|12|16|auto")
      ->default_str("auto");
}

void AddTagCentresOption(CLI::App* app, TagCentres* centres) {
  app->add_option_function<std::string>(
         "--tag-centres",
         [centres](const std::string& word) {
           *centres = word == "coverage" ? TagCentres::kCoverage
                      : word == "model"  ? TagCentres::kModel
                      : word == "auto"   ? TagCentres::kModelWhereMoving
                                         : TagCentres::kHomography;
         },
         "homography: libapriltag's own quad fit; coverage: each tag's corners and centre then refined from its "
         "black border's edges by area coverage (better for large, sharp tags, 40 px and more; worse for small, "
         "compressed ones); model: each tag's whole pattern fitted to its pixels, with the blur (the most "
         "accurate on small, blurred or compressed tags; run takes 4 to 5 times as long); auto: model for the "
         "tags that moved 0.5 px or more since the frame before, and for a still tag every 10th frame, carrying "
         "that fit's shift to the frames between (model's accuracy at about 60% of its time)")
      ->check(CLI::IsMember({"auto", "coverage", "homography", "model"}))
      ->type_name("homography|coverage|model|auto")
      ->default_str("homography");
}

std::string PatternFitCount(const DigitiseSummary& summary, TagCentres centres) {
  std::string count =
      std::to_string(summary.model_fitted) + " of " + std::to_string(summary.detections) + " fitted by their pattern";
  if (centres == TagCentres::kModelWhereMoving)
    count += " and " + std::to_string(summary.model_carried) + " carrying a still tag's fit";
  return count;
}

std::string PatternFitRule(const TagTrackerOptions& given, bool fields) {
  const TagTrackerOptions tags = fields ? ForFields(given) : given;
  if (tags.detector.centres != TagCentres::kModelWhereMoving) return "the others' fits were refused";
  char text[200];
  std::snprintf(text, sizeof text,
                "a tag that moved %g px or more since the %s before is fitted, a still one every %d %s; the others' "
                "fits were refused",
                tags.model_min_motion_px, fields ? "field" : "frame", tags.still_refit_frames,
                fields ? "fields" : "frames");
  return text;
}

void AddDigitiseOptions(CLI::App* app, DigitiseOptions* o) {
  app->add_option("--family", o->tags.detector.family, "AprilTag family")->default_val("tag36h11");
  AddTagCentresOption(app, &o->tags.detector.centres);
  AddFieldsOption(app, &o->video.fields);
  app->add_option("--fps", o->video.fps_override, "ignore the timestamps: time = frame / FPS (for broken containers)")
      ->check(kPositive);
  app->add_option_function<float>(
         "--quad-decimate",
         [o](float d) {
           o->tags.detector.quad_decimate = d;
           o->tags.full_frame_decimate = d;
         },
         "decimation of the whole-frame search for tags (1: full resolution; 1.5 or a whole number, others are "
         "taken down to one of those); less where the smallest tag seen would be under 12 px, and halved on the "
         "fields of interlaced video, which are half as tall")
      ->check(CLI::Range(1.0, 8.0))
      ->default_str("2");
  app->add_option("--full-frame-every", o->tags.full_frame_interval,
                  "search the frame every N frames for new tags: after the first frame, only what changed since "
                  "it was last searched (blocks whose grey levels moved beyond a change of the whole image's "
                  "lighting)")
      ->check(CLI::Range(1, 10000))
      ->default_val(10);
  app->add_flag_function(
      "--search-whole-frame", [o](std::int64_t) { o->tags.search_min_change_grey = 0.0; },
      "search the whole of every N-th frame for new tags, not only what changed (slower; for a moving camera it "
      "makes no difference)");
  app->add_flag_function(
      "--no-tracking", [o](std::int64_t count) { o->tags.tracking = count == 0; },
      "search the whole frame every frame (slower)");
  app->add_flag("--keep-overlapping-tags", o->tags.keep_overlapping_plates,
                "keep tags whose plate (the tag and its white border) overlaps another's or leaves the image; by "
                "default they are left out of that frame, as the edge libapriltag fits may be the other plate's");
  app->add_option("--min-margin", o->tags.detector.min_decision_margin,
                  "drop tag detections with a decision margin below this")
      ->default_val(15.0);
}

void AddFieldsOption(CLI::App* app, VideoReaderOptions::Fields* fields) {
  app->add_option_function<std::string>(
         "--fields",
         [fields](const std::string& word) {
           *fields = word == "off"   ? VideoReaderOptions::Fields::kOff
                     : word == "tff" ? VideoReaderOptions::Fields::kTopFirst
                     : word == "bff" ? VideoReaderOptions::Fields::kBottomFirst
                                     : VideoReaderOptions::Fields::kAuto;
         },
         "split interlaced video into fields: auto (as the stream is flagged), off, tff, bff")
      ->check(CLI::IsMember({"auto", "off", "tff", "bff"}))
      ->default_str("auto");
}

void AddDltdvOption(CLI::App* app, const std::string& help, std::vector<double>* heights) {
  app->add_option_function<std::string>(
         "--dltdv", [heights](const std::string& text) { ParseHeights(text, heights); }, help)
      ->check(
          [](const std::string& text) {
            std::vector<double> h;
            return ParseHeights(text, &h) ? std::string() : "expected image heights in px, H or H1,H2,...";
          },
          "HEIGHTS")
      ->type_name("H[,H...]");
}

void AddWeightColumnOption(CLI::App* app, UvCsvOptions* options) {
  app->add_option_function<std::string>(
         "--weight-column", [options](const std::string& name) { options->weight_column = name == "none" ? "" : name; },
         "the CSVs' column of row weights in (0, 1] (a keypoint's likelihood): they weight each observation in the "
         "offset search, its interval and the 3D; none: every row weighs 1")
      ->default_str("weight")
      ->type_name("NAME");
}

CLI::Option* AddFrameRangeOption(CLI::App* app, const std::string& name, const std::string& help, int* first,
                                 int* last) {
  return app
      ->add_option_function<std::string>(
          name, [first, last](const std::string& text) { ParseFrameRange(text, first, last); }, help)
      ->check(
          [](const std::string& text) {
            int a, b;
            return ParseFrameRange(text, &a, &b) ? std::string() : "expected A:B with 0 <= A <= B";
          },
          "")
      ->type_name("A:B");
}

}  // namespace dltsync
