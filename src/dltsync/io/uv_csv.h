// The digitised-data CSV (interface.md): header first, then
//   frame,time_s,marker,u,v[,extra columns...]
// one row per marker per frame in which it was seen; u, v in pixels (OpenCV
// convention), time_s on the camera's own clock.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dltsync/core/digitised.h"

namespace dltsync {

struct UvCsvOptions {
  // Columns to take u and v from; another pair of the file's extra columns
  // may be named (for instance u_raw, v_raw for distorted detections).
  std::string u_column = "u";
  std::string v_column = "v";
  // The column of each row's weight (DigitisedRow::weight), in (0, 1];
  // rows weigh 1 where the file has no such column, or with this empty.
  std::string weight_column = "weight";
};

// Reads the file a row at a time, in file order, handing each to sink (so a
// long file is never whole in memory). Errors name the file, the line and
// what was expected; false also when sink returns false.
using DigitisedRowSink = std::function<bool(const DigitisedRow& row, std::string* error)>;
bool ReadUvCsv(const std::string& path, const UvCsvOptions& options, const DigitisedRowSink& sink, std::string* error);
// The same, every row into *rows.
bool ReadUvCsv(const std::string& path, const UvCsvOptions& options, std::vector<DigitisedRow>* rows,
               std::string* error);

// The file's text, times to the microsecond and beyond (9 decimals), pixel
// coordinates to 1e-4 px; a weight column (4 decimals) when some row's
// weight is not 1.
std::string FormatUvCsv(const std::vector<DigitisedRow>& rows);

// detect's CSV: the five columns, then decision_margin (2 decimals) and
// hamming. The header line, and one line per row.
std::string DetectedRowsCsvHeader();
std::string FormatDetectedRows(const std::vector<DetectedRow>& rows);
// Each row's time, u and v as FormatDetectedRows writes them (9 and 4
// decimals) and a reader parses them back: what run's stages work on, so
// that they see exactly the numbers of the *_uv.csv it writes, and sync on
// those files agrees with it to the last digit.
void RoundAsWritten(std::vector<DetectedRow>* rows);

}  // namespace dltsync
