// apiary: the offline tool. Plans a formation reconfiguration, evaluates a plan, runs the
// optimisers on benchmark functions, and measures the kernel.
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "apiary/app/exit_codes.hpp"
#include "apiary/check.hpp"
#include "apiary/process/parse_command_line.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"apiary - UAV formation reconfiguration planning (Yang et al., Drones 2023)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "apiary 0.1.0");
  apiary::cli::AddPlanCommand(app);
  apiary::cli::AddEvaluateCommand(app);
  apiary::cli::AddValidateCommand(app);
  apiary::cli::AddInitCommand(app);
  apiary::cli::AddFunctionsCommand(app);
  apiary::cli::AddBenchCommand(app);
  apiary::cli::AddCompareCommand(app);
  apiary::cli::AddReproduceCommand(app);
  apiary::cli::AddExportCommand(app);
  apiary::cli::AddPlotCommand(app);
  try {
    // A bad command line: one line and exit 2 (the subcommands run inside the parse).
    if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary")) return *code;
  } catch (const apiary::app::NotCertified& e) {
    std::fprintf(stderr, "apiary: NOT CERTIFIED: %s\n", e.what());
    return apiary::app::kExitNotCertified;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "apiary: error: %s\n", apiary::kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
