// Helpers for commands that make many independent optimiser runs (`apiary compare`,
// `apiary reproduce`): parallel runs with a progress bar, the output directory, the best
// value per cycle of a run, and summary statistics.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "apiary/optimizer.hpp"

namespace apiary::app {

// Runs task(0 .. total-1) on `jobs` threads (0: one per core); task returns a label for
// the progress bar (mode: auto, always, never). The first exception a task throws is
// rethrown after every thread has stopped; no new task starts after it.
void ParallelRuns(int total, int jobs, const std::string& label, const std::string& progress,
                  const std::function<std::string(int)>& task);

// Creates `dir` and its parents (like mkdir -p). Throws std::runtime_error naming `flag`,
// the path and the reason when a part exists but is not a directory or cannot be made.
void MakeDirectories(const std::string& dir, const std::string& flag);

// A run's best-so-far J and evaluation count at every cycle 0..cycles (a step function of
// its trace; NaN before the first trace point).
struct PerCycle {
  std::vector<double> J, evaluations;
};
PerCycle BestPerCycle(const RunResult& r, int cycles);

// Of a non-empty sample (NaN for an empty one); Std is the sample standard deviation
// (0 for fewer than two values).
double Mean(const std::vector<double>& v);
double Median(std::vector<double> v);
double Std(const std::vector<double>& v);

}  // namespace apiary::app
