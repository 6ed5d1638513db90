// apiary-worker: evaluates the planner's candidate batches over DDS (role: worker.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>

#include "apiary/check.hpp"
#include "apiary/dds/cli.hpp"
#include "apiary/process/log_sink.hpp"
#include "apiary/process/parse_command_line.hpp"
#include "apiary/process/signals.hpp"
#include "worker.hpp"

int main(int argc, char** argv) {
  using namespace apiary::service;
  CLI::App app{"apiary-worker - evaluates candidate batches for apiary-planner over DDS"};
  WorkerOptions o;
  o.name = DefaultWorkerName();
  app.add_option("--name", o.name, "Worker name (1-64 of [A-Za-z0-9_-]; default <host>-<pid>)");
  app.add_option("--domain", o.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  apiary::dds::AddConnectionOptions(app, o.network, o.qos, o.security);
  app.add_option("--threads", o.threads, "Evaluation threads")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary-worker")) return *code;
  try {
    LogToStderr("worker " + o.name);
    InstallStopHandlers();
    Worker worker(o);
    worker.Run(StopRequested());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "apiary-worker: error: %s\n", apiary::kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-worker: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
