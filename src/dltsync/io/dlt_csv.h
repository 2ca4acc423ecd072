// DLT coefficient files (interface.md): 11 lines, L1 first, one coefficient
// per line, one comma-separated column per camera, no header; the layout of
// DLTdv and Argus, in dltsync's pixel convention ((0,0) the centre of the
// top-left pixel, v down). 12 lines: L12 follows, the DLT's radial term;
// 16 lines: L12..L16 follow, three radial and two decentering terms
// (dlt_types.h states the model and the units). A file holds one line count
// for all its cameras: a camera with fewer terms is written with zeros.
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/dlt_types.h"

namespace dltsync {

bool ReadDltCsv(const std::string& path, std::vector<Dlt>* dlts, std::string* error);
std::string FormatDltCsv(const std::vector<Dlt>& dlts);

}  // namespace dltsync
