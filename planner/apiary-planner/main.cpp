// apiary-planner: plans formation reconfigurations from live agent states over DDS
// (role: planner.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>

#include "apiary/check.hpp"
#include "apiary/config.hpp"
#include "apiary/process/log_sink.hpp"
#include "apiary/process/parse_command_line.hpp"
#include "apiary/process/signals.hpp"
#include "planner.hpp"

int main(int argc, char** argv) {
  using namespace apiary::service;
  CLI::App app{"apiary-planner - plans formation reconfigurations from live agent states over DDS"};
  PlannerOptions o;
  RegisterPlannerOptions(app, o);
  if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary-planner"))
    return *code;
  try {
    LogToStderr("planner");
    InstallStopHandlers();
    Planner planner(o, apiary::LoadScenarioFile(o.scenario));
    return planner.Run(StopRequested());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "apiary-planner: error: %s\n", apiary::kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-planner: error: %s\n", e.what());
    return 1;
  }
}
