// Where a process's log goes: stderr, one line per message, prefixed with the program's
// name ("apiary-planner: warning: ..."), messages below `min_level` dropped.
#pragma once

#include <string>

#include "apiary/log.hpp"

namespace apiary::service {

void LogToStderr(const std::string& program, log::Level min_level = log::Level::kInfo);

}  // namespace apiary::service
