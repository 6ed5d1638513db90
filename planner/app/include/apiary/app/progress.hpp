// Progress on a terminal (stderr); silent when stderr is not a terminal.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>

#include "apiary/app/finish_plan.hpp"

namespace apiary::app {

// A one-line progress bar.
class ProgressBar {
 public:
  // mode: "auto" (only on a terminal), "always" or "never".
  ProgressBar(std::string label, double total, const std::string& mode = "auto");
  ~ProgressBar();
  void Update(double done, const std::string& detail);
  void Finish();
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  double total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

// The whole plan pipeline on one line: the stage (construction, search, the starts'
// refinements and certificates), how far it is, the time so far and an estimate of the time
// left in the stage: from the evaluation rate in the search, from the starts finished in the
// refinement ("?" until the first is). Redrawn four times a second by a thread of its own,
// so the clock moves while a refinement runs. Feed it with Search (the search's trace
// points) and Stage (PlanWithStarts' StageFn).
class PipelineProgress {
 public:
  PipelineProgress(double search_total, bool by_cycles, const std::string& mode = "auto");
  ~PipelineProgress();
  void Search(const TracePoint& p);
  void Stage(const StageEvent& e);
  void Finish();

 private:
  void Draw();
  std::string Line();

  bool enabled_;
  double search_total_;
  bool by_cycles_;
  std::mutex m_;
  StageEvent stage_;
  bool started_ = false;
  double search_done_ = 0;
  std::string search_detail_;
  std::chrono::steady_clock::time_point start_, stage_start_;
  std::atomic<bool> stop_{false};
  std::thread ticker_;
};

}  // namespace apiary::app
