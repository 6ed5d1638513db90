// A one-line progress bar on a terminal (stderr); silent when stderr is not a terminal.
#pragma once

#include <chrono>
#include <string>

namespace apiary::app {

class ProgressBar {
 public:
  // mode: "auto" (only on a terminal), "always" or "never".
  ProgressBar(std::string label, double total, const std::string& mode = "auto");
  ~ProgressBar();
  void Update(double done, const std::string& detail);
  void Finish();

 private:
  std::string label_;
  double total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace apiary::app
