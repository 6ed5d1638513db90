// The logging seam: library code reports through one process-wide sink, and the process
// decides where it goes (apiary/process/log_sink.hpp writes to stderr with the program's
// name). With no sink installed, messages are dropped: the core never prints by itself.
#pragma once

#include <functional>
#include <string>

namespace apiary::log {

enum class Level { kDebug, kInfo, kWarning, kError };

using Sink = std::function<void(Level level, const std::string& message)>;

// Installs `sink` (an empty one drops every message). Thread-safe; the sink itself may be
// called from any thread, one message at a time.
void SetSink(Sink sink);
void Write(Level level, const std::string& message);

inline void Debug(const std::string& m) { Write(Level::kDebug, m); }
inline void Info(const std::string& m) { Write(Level::kInfo, m); }
inline void Warning(const std::string& m) { Write(Level::kWarning, m); }
inline void Error(const std::string& m) { Write(Level::kError, m); }

}  // namespace apiary::log
