// Shared pieces of `apiary reproduce` (docs/results.md): the arguments, parallel runs, and
// the plotting step.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "apiary/config.hpp"

namespace apiary::cli {

struct ReproduceArgs {
  std::string experiment;
  int runs = 0;  // 0: the experiment's own default (the paper's count)
  std::uint64_t seed = 1;
  std::string out = "out/reproduce";
  std::string preset = APIARY_CONFIG_DIR "/optimizers/paper.yaml";
  bool quick = false;
  bool plot = true;
  int jobs = 0;
  std::string progress = "auto";

  // --runs (at most quick_default with --quick), or the experiment's default.
  int RunsOr(int paper_default, int quick_default) const;
};

// Runs task(0..total-1) in parallel (--jobs) with a progress bar (--progress).
void ParallelRuns(const ReproduceArgs& args, const std::string& label, int total,
                  const std::function<std::string(int)>& task);

// Draws the experiment's figures from its JSON in args.out with scripts/plot_reproduce.py
// (Debian's python3-matplotlib; $APIARY_PYTHON overrides /usr/bin/python3). Throws
// std::runtime_error when the plotting step fails. Does nothing when args.plot is false.
void Plot(const ReproduceArgs& args, const std::string& experiment);

// The experiments other than table2 (reproduce_formation.cpp).
void Fig5(const ReproduceArgs& args);
void Fig6to8(const ReproduceArgs& args);
void Fig9(const ReproduceArgs& args);
void Fig10(const ReproduceArgs& args);
void Ablations(const ReproduceArgs& args);

}  // namespace apiary::cli
