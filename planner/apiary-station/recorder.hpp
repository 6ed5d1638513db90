// `apiary-station record`: the domain tap's records as JSON lines (docs/recording.md).
//
// The first line is the header (format, version, the schema), then one line per record as
// the tap hands them on, and on a clean stop (SIGINT/SIGTERM, --seconds) an "end" record with
// the counts. Every line is written whole and the file is flushed after each batch (every
// 50 ms at most), so an interrupted recording is still readable line by line: at worst its
// last line is cut, and the "end" record is missing.
#pragma once

#include <atomic>
#include <string>

#include "tap.hpp"

namespace apiary::service {

// Records until `stop` or `seconds` (0: no limit); 0, or throws std::runtime_error if the
// file cannot be written.
int Record(TapOptions o, const std::string& file, double seconds, const std::atomic<bool>& stop);

}  // namespace apiary::service
