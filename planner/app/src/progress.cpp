#include "apiary/app/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <stdexcept>

namespace apiary::app {
namespace {

bool Enabled(const std::string& mode) {
  if (mode == "auto") return isatty(fileno(stderr)) != 0;
  if (mode == "always") return true;
  if (mode == "never") return false;
  throw std::invalid_argument("--progress = '" + mode + "': must be auto, always or never");
}

std::string Bar(double f) {
  f = f < 0 ? 0 : (f > 1 ? 1 : f);
  const int width = 24, filled = static_cast<int>(f * width);
  return std::string(filled, '#') + std::string(width - filled, '.');
}

std::string Seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, double total, const std::string& mode)
    : label_(std::move(label)), total_(total > 0 ? total : 1), enabled_(Enabled(mode)) {
  start_ = last_ = std::chrono::steady_clock::now();
}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(double done, const std::string& detail) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double f = done / total_ > 1 ? 1 : done / total_;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "\r%s [%s] %3.0f%% %6.1fs  %s\x1b[K", label_.c_str(), Bar(f).c_str(),
               100 * f, elapsed, detail.c_str());
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (enabled_ && !finished_) std::fprintf(stderr, "\n");
  finished_ = true;
}

PipelineProgress::PipelineProgress(double search_total, bool by_cycles, const std::string& mode)
    : enabled_(Enabled(mode)),
      search_total_(search_total > 0 ? search_total : 1),
      by_cycles_(by_cycles) {
  start_ = stage_start_ = std::chrono::steady_clock::now();
  if (!enabled_) return;
  ticker_ = std::thread([this] {
    while (!stop_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      if (!stop_) Draw();
    }
  });
}

PipelineProgress::~PipelineProgress() { Finish(); }

void PipelineProgress::Search(const TracePoint& p) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(m_);
  search_done_ = by_cycles_ ? p.cycle : static_cast<double>(p.evaluations);
  char b[128];
  std::snprintf(b, sizeof b, "best J %.4g, T %.1f s (search model)", p.best.J, p.best.T);
  search_detail_ = b;
}

void PipelineProgress::Stage(const StageEvent& e) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(m_);
  if (!started_ || e.stage != stage_.stage || e.done == 0)
    stage_start_ = std::chrono::steady_clock::now();
  started_ = true;
  stage_ = e;
}

std::string PipelineProgress::Line() {
  std::lock_guard<std::mutex> lock(m_);
  const auto now = std::chrono::steady_clock::now();
  const double total_s = std::chrono::duration<double>(now - start_).count();
  const double stage_s = std::chrono::duration<double>(now - stage_start_).count();
  double f = 0;
  std::string left = "?", detail;
  switch (stage_.stage) {
    case StageEvent::Stage::kSearch:
      f = search_done_ / search_total_;
      if (f > 0.02) left = Seconds(stage_s * (1 - f) / f);
      detail = search_detail_;
      break;
    case StageEvent::Stage::kRefine:
    case StageEvent::Stage::kConstruct:
      f = stage_.total > 0 ? static_cast<double>(stage_.done) / stage_.total : 0;
      if (stage_.done > 0) left = Seconds(stage_s * (stage_.total - stage_.done) / stage_.done);
      detail = std::to_string(stage_.done) + " of " + std::to_string(stage_.total) + " start" +
               (stage_.total == 1 ? "" : "s") + " done";
      break;
    case StageEvent::Stage::kDone:
      f = 1;
      left = "0 s";
      break;
  }
  char b[512];
  std::snprintf(b, sizeof b, "%s%s [%s] %3.0f%%  %s so far, ~%s left in this stage  %s",
                stage_.fallback ? "(second try) " : "", StageName(stage_.stage), Bar(f).c_str(),
                100 * (f > 1 ? 1 : f), Seconds(total_s).c_str(), left.c_str(), detail.c_str());
  return b;
}

void PipelineProgress::Draw() {
  const std::string line = Line();
  std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
  std::fflush(stderr);
}

void PipelineProgress::Finish() {
  if (!enabled_ || stop_.exchange(true)) return;
  if (ticker_.joinable()) ticker_.join();
  Draw();
  std::fprintf(stderr, "\n");
}

}  // namespace apiary::app
