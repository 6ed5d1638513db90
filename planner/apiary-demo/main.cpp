// apiary-demo: the main job, a whole swarm on loopback (role: demo.hpp). Exits 0 only if
// the demo succeeded.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>

#include "apiary/check.hpp"
#include "apiary/process/parse_command_line.hpp"
#include "apiary/process/signals.hpp"
#include "demo.hpp"

int main(int argc, char** argv) {
  using namespace apiary::service;
  CLI::App app{"apiary-demo - a whole swarm on loopback: agents, workers, planner"};
  DemoOptions o;
  o.scenario_file = APIARY_CONFIG_DIR "/scenarios/paper_v5.yaml";
  RegisterDemoOptions(app, o);
  // The help names the shipped file, not the source tree's absolute path that is read.
  app.get_option("--scenario")->default_str("config/scenarios/paper_v5.yaml (shipped)");
  if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary-demo")) return *code;
  try {
    InstallStopHandlers();
    const DemoOutcome outcome = Demo(o).Run(StopRequested());
    outcome.Print(stdout);
    return outcome.ok() ? 0 : 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "apiary-demo: error: %s\n", apiary::kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-demo: error: %s\n", e.what());
    return 1;
  }
}
