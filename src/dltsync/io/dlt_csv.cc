#include "dltsync/io/dlt_csv.h"

#include <algorithm>
#include <cstdio>

#include "dltsync/io/text_table.h"

namespace dltsync {

bool ReadDltCsv(const std::string& path, std::vector<Dlt>* dlts, std::string* error) {
  dlts->clear();
  std::vector<TextRow> table;
  if (!ReadTextTable(path, &table, error)) return false;
  const int lines = static_cast<int>(table.size());
  if (lines != 11 && lines != 12 && lines != 16) {
    *error = path + ": expected 11 lines (L1..L11, one column per camera), or 12 or 16 with distortion terms, found " +
             std::to_string(lines);
    return false;
  }
  const size_t cameras = table.front().fields.size();
  dlts->assign(cameras, Dlt{});
  for (int k = 0; k < lines; ++k) {
    const TextRow& r = table[k];
    if (r.fields.size() != cameras) {
      *error = path + ":" + std::to_string(r.line) + ": expected " + std::to_string(cameras) +
               " columns (one per camera) as on line 1, found " + std::to_string(r.fields.size());
      return false;
    }
    for (size_t c = 0; c < cameras; ++c) {
      Dlt& dlt = (*dlts)[c];
      dlt.distortion_terms = lines - 11;
      if (!ParseFiniteDouble(r.fields[c], k < 11 ? &dlt.L[k] : &dlt.D[k - 11])) {
        *error = path + ":" + std::to_string(r.line) + ": L" + std::to_string(k + 1) + " of camera " +
                 std::to_string(c + 1) + " must be a finite number, found '" + r.fields[c] + "'";
        return false;
      }
    }
  }
  return true;
}

std::string FormatDltCsv(const std::vector<Dlt>& dlts) {
  int terms = 0;
  for (const Dlt& d : dlts) terms = std::max(terms, d.distortion_terms);
  std::string out;
  char buffer[64];
  for (int k = 0; k < 11 + terms; ++k) {
    for (size_t c = 0; c < dlts.size(); ++c) {
      // A camera with fewer terms than the file has zeros for the rest.
      const double value = k < 11 ? dlts[c].L[k] : (k - 11 < dlts[c].distortion_terms ? dlts[c].D[k - 11] : 0.0);
      std::snprintf(buffer, sizeof buffer, "%s%.17g", c ? "," : "", value);
      out += buffer;
    }
    out += "\n";
  }
  return out;
}

}  // namespace dltsync
