#include "apiary/process/log_sink.hpp"

#include <cstdio>

namespace apiary::service {

void LogToStderr(const std::string& program, log::Level min_level) {
  log::SetSink([program, min_level](log::Level level, const std::string& message) {
    if (level < min_level) return;
    const char* tag = level == log::Level::kWarning ? "warning: "
                      : level == log::Level::kError ? "error: "
                                                    : "";
    std::fprintf(stderr, "%s: %s%s\n", program.c_str(), tag, message.c_str());
  });
}

}  // namespace apiary::service
