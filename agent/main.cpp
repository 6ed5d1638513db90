// apiary-agent: one simulated UAV that flies Apiary plans over DDS (role: agent.hpp).
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>

#include "agent.hpp"
#include "apiary/check.hpp"
#include "apiary/config.hpp"
#include "apiary/process/log_sink.hpp"
#include "apiary/process/parse_command_line.hpp"
#include "apiary/process/signals.hpp"

int main(int argc, char** argv) {
  using namespace apiary::service;
  CLI::App app{"apiary-agent - one simulated UAV that flies Apiary plans over DDS"};
  AgentOptions o;
  RegisterAgentOptions(app, o);
  if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary-agent")) return *code;
  // Before the DDS participant exists, so that every thread it starts inherits it.
  if (o.nice > 0 && setpriority(PRIO_PROCESS, 0, o.nice) != 0) {
    std::perror("apiary-agent: warning: --nice");
  }
  try {
    LogToStderr("agent " + std::to_string(o.uav));
    InstallStopHandlers();
    Agent agent(o, apiary::LoadScenarioFile(o.scenario));
    return agent.Run(StopRequested());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "apiary-agent: error: %s\n", apiary::kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-agent: error: %s\n", e.what());
    return 1;
  }
}
