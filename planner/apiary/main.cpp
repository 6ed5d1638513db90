// apiary: the offline tool. Plans a formation reconfiguration, evaluates a plan, runs the
// optimisers on benchmark functions, and measures the kernel.
#include <cstdio>
#include <exception>
#include <new>

#include "apiary/check.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"apiary - UAV formation reconfiguration planning (Yang et al., Drones 2023)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "apiary 0.1.0");
  apiary::cli::AddPlanCommand(app);
  apiary::cli::AddEvaluateCommand(app);
  apiary::cli::AddFunctionsCommand(app);
  apiary::cli::AddBenchCommand(app);
  apiary::cli::AddCompareCommand(app);
  apiary::cli::AddReproduceCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "apiary: error: %s\n", apiary::kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
