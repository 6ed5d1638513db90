// The logging seam: library code reports through one process-wide sink, and the process
// decides where it goes (apiary/process/log_sink.hpp writes to stderr with the program's
// name). With no sink installed, messages are dropped: the core never prints by itself.
#pragma once

#include <functional>
#include <map>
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

// Warnings that a peer on the network can cause (rejected samples): the first `first` of
// each kind are logged, then one in `every` with the running count, so that a flood of
// forged samples is counted without flooding the log. Not thread-safe: one per thread.
class Throttle {
 public:
  explicit Throttle(long first = 5, long every = 1000) : first_(first), every_(every) {}
  // `kind` groups the messages counted together; empty: the message with its digits
  // removed (so "batch 17: ..." and "batch 18: ..." are one kind, other reasons another).
  void Warning(const std::string& kind, const std::string& message) {
    std::string key = kind;
    if (key.empty()) {
      for (char c : message)
        if (c < '0' || c > '9') key += c;
    }
    const long n = ++counts_[key];
    if (n <= first_) {
      log::Warning(message + (n == first_ ? " (further ones of this kind: 1 in " +
                                                std::to_string(every_) + " logged)"
                                          : ""));
    } else if (n % every_ == 0) {
      log::Warning(message + " (" + std::to_string(n) + " of this kind so far)");
    }
  }

 private:
  long first_, every_;
  std::map<std::string, long> counts_;
};

}  // namespace apiary::log
