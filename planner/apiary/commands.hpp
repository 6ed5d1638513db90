// The subcommands of `apiary`. Each Add* registers its options and its callback.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "apiary/app/run_options.hpp"

namespace apiary::cli {

using app::DefaultPreset;
using app::FitGaHorizon;
using app::RunOptions;

void AddPlanCommand(CLI::App& app);
void AddEvaluateCommand(CLI::App& app);
void AddFunctionsCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddCompareCommand(CLI::App& app);
void AddReproduceCommand(CLI::App& app);
void AddExportCommand(CLI::App& app);
void AddValidateCommand(CLI::App& app);
void AddInitCommand(CLI::App& app);
void AddPlotCommand(CLI::App& app);

}  // namespace apiary::cli
