#include "apiary/app/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <stdexcept>

namespace apiary::app {

ProgressBar::ProgressBar(std::string label, double total, const std::string& mode)
    : label_(std::move(label)), total_(total > 0 ? total : 1) {
  if (mode == "auto")
    enabled_ = isatty(fileno(stderr)) != 0;
  else if (mode == "always")
    enabled_ = true;
  else if (mode == "never")
    enabled_ = false;
  else
    throw std::invalid_argument("--progress = '" + mode + "': must be auto, always or never");
  start_ = last_ = std::chrono::steady_clock::now();
}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(double done, const std::string& detail) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double f = done / total_ > 1 ? 1 : done / total_;
  const int width = 30, filled = static_cast<int>(f * width);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::string bar(filled, '#');
  bar += std::string(width - filled, '.');
  std::fprintf(stderr, "\r%s [%s] %3.0f%% %6.1fs  %s\x1b[K", label_.c_str(), bar.c_str(), 100 * f,
               elapsed, detail.c_str());
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (enabled_ && !finished_) std::fprintf(stderr, "\n");
  finished_ = true;
}

}  // namespace apiary::app
