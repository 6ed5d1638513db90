#include "apiary/log.hpp"

#include <mutex>

namespace apiary::log {
namespace {
std::mutex& SinkMutex() {
  static std::mutex m;
  return m;
}
Sink& CurrentSink() {
  static Sink sink;
  return sink;
}
}  // namespace

void SetSink(Sink sink) {
  std::lock_guard<std::mutex> lock(SinkMutex());
  CurrentSink() = std::move(sink);
}

void Write(Level level, const std::string& message) {
  std::lock_guard<std::mutex> lock(SinkMutex());
  if (CurrentSink()) CurrentSink()(level, message);
}

}  // namespace apiary::log
