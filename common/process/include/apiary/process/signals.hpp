// SIGINT/SIGTERM -> a flag the service loops poll, so every process stops cleanly.
#pragma once

#include <atomic>
#include <csignal>

namespace apiary::service {

inline std::atomic<bool>& StopRequested() {
  static std::atomic<bool> flag{false};
  return flag;
}

inline void InstallStopHandlers() {
  auto handler = +[](int) { StopRequested() = true; };
  std::signal(SIGINT, handler);
  std::signal(SIGTERM, handler);
}

}  // namespace apiary::service
