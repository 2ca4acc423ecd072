// What the commands share: the exit statuses and how a failure is told,
// and the options several commands take, parsed into the library's own
// Options structs (one mapping, here).
//
// One rule for every command (interface.md): a command-line option that is
// malformed or out of range (CLI11's checks, or an Options::IsValid that
// fails) is bad usage, exit 2; an input that cannot be read or parsed, or
// work that fails, exit 1. Both print one line, "dltsync COMMAND: what".
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "dltsync/io/uv_csv.h"
#include "dltsync/sync/offset_search.h"
#include "dltsync/video/video_reader.h"
#include "pipeline/digitise.h"

namespace dltsync {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;
constexpr int kExitNotGenlocked = 3;

// Prints "dltsync <command>: <message>" on stderr and returns status.
int Fail(const std::string& command, const std::string& message, int status);
// Prints each warning as "warning: <w>" on stderr.
void PrintWarnings(const std::vector<std::string>& warnings);

// One camera's answer, as run and sync print it: its offset in ms and in
// its own periods (`periods`: "frames", or "fields" where the video was split
// into fields), the 95% interval, the rate where it was estimated. An
// offset that is not determined leads with that, its note, and its
// candidates side by side (R in `units`), none shown as the answer.
std::string CameraSummaryLine(const CameraSync& camera, const std::string& periods, bool free_rate,
                              bool interval_includes_calibration, const std::string& units);

// An estimated line time (--line-time free) as run and sync print it: in us
// a row with its 95% interval, or "undetermined" and why; "" for a line
// time that was given.
std::string LineTimeSummaryLine(const CameraSync& camera);

// The joint refinement of the calibration as run and sync print it: kept
// (its errors before and after: the control points' DLT error in `units`,
// or, from the given DLTs alone, the moving markers' held-out reprojection
// error in px), or why not; "" where it was not tried.
std::string RefinementSummaryLine(const CalibrationRefinementReport& refinement, const std::string& units);

// Number checks whose messages read well ("must be above 0, found -1"),
// where CLI11's own print the largest double as the range's end.
extern const CLI::Validator kPositive;
extern const CLI::Validator kNonNegative;

// --max-offset, --rate, --tolerance, --reference (1-based on the command
// line), --line-time, --sync-span: the options sync, run and check-genlock share
// (interface.md), straight into *options.
void AddSyncOptions(CLI::App* app, SyncOptions* options);

// --model 11|12|16|auto: the DLT that calibrate, run and check-genlock fit
// (auto: for each camera the one whose held-out error is lowest, see
// RecommendDltModel). Stored as the parameter count, 0 for auto.
void AddDltModelOption(CLI::App* app, int* parameters);

// --tag-centres homography|coverage|model|auto: how AprilTag centres are
// measured (AprilTagOptions::centres; homography, libapriltag's, is the
// default; auto is kModelWhereMoving).
void AddTagCentresOption(CLI::App* app, TagCentres* centres);
// For detect's and run's count of the detections their pattern measured:
// "F of N fitted by their pattern" (with auto, then "and C carrying a still
// tag's fit"), and
// the rule that chose them (fields: the video was split into fields, whose
// tracker options are ForFields').
std::string PatternFitCount(const DigitiseSummary& summary, TagCentres centres);
std::string PatternFitRule(const TagTrackerOptions& tags, bool fields);

// The digitising options detect, run and check-genlock share, one
// definition, straight into *options: --family, --tag-centres, --fields,
// --fps, --quad-decimate, --full-frame-every, --search-whole-frame,
// --no-tracking, --keep-overlapping-tags, --min-margin.
void AddDigitiseOptions(CLI::App* app, DigitiseOptions* options);

// --fields auto|off|tff|bff into *fields.
void AddFieldsOption(CLI::App* app, VideoReaderOptions::Fields* fields);

// --dltdv HEIGHT or H1,H2,...: image heights, px, of a DLT file in
// DLTdv/Argus's convention (CLI11 checks the form).
void AddDltdvOption(CLI::App* app, const std::string& help, std::vector<double>* heights);

// --weight-column NAME into options->weight_column: the digitised CSVs'
// column of row weights (docs/formats.md), "none" for every row at 1.
void AddWeightColumnOption(CLI::App* app, UvCsvOptions* options);

// "1080" or "1080,720" -> heights; false on anything else.
bool ParseHeights(const std::string& text, std::vector<double>* heights);
// "1.6e-5", "0,1.6e-5", "0.03/1080,0" (a readout of 0.03 s over 1080 rows)
// or "free,0" -> line times, s a row, each |l| < 1e-3 however given (NaN
// for free: SyncOptions::line_time_s).
bool ParseLineTimes(const std::string& text, std::vector<double>* line_times_s);
// "A:B" -> [A, B], both included, A <= B, both >= 0.
bool ParseFrameRange(const std::string& text, int* first, int* last);

// A:B frame range into first and last (both included, 0 <= A <= B).
CLI::Option* AddFrameRangeOption(CLI::App* app, const std::string& name, const std::string& help, int* first,
                                 int* last);

}  // namespace dltsync
