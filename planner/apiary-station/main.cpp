// apiary-station: a minimal ground station (role: station.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>

#include "apiary/check.hpp"
#include "apiary/dds/cli.hpp"
#include "apiary/process/signals.hpp"
#include "station.hpp"

int main(int argc, char** argv) {
  using namespace apiary::service;
  CLI::App app{"apiary-station - watch the swarm or send a formation request"};
  app.require_subcommand(1);
  StationOptions o;
  app.add_option("--domain", o.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  apiary::dds::AddConnectionOptions(app, o.network, o.qos, o.security);

  auto* watch = app.add_subcommand("watch", "Print planner status and agent reports");
  std::vector<int> uavs{1, 2, 3, 4, 5};
  double seconds = 0;
  watch->add_option("--uavs", uavs, "UAV ids whose reports to print")->capture_default_str();
  watch->add_option("--seconds", seconds, "Stop after this long (0: until interrupted)")
      ->capture_default_str();

  auto* request =
      app.add_subcommand("request", "Send a formation request; wait for the planner's answer");
  msg::FormationRequest_ req;
  std::vector<double> offsets;
  double d_safe = 0, d_comm = 0, timeout = 600;
  std::string optimizer;
  unsigned long long evals = 0, seed = 0;
  unsigned request_id = 1;
  request->add_option("--id", request_id, "Request id")->capture_default_str();
  request->add_option("--target", offsets, "Target offsets, 3 per UAV in scenario order (m)");
  request->add_option("--d-safe-m", d_safe, "Safety distance (m; 0: the scenario's)");
  request->add_option("--d-comm-m", d_comm, "Communication range (m; 0: the scenario's)");
  request->add_option("--optimizer", optimizer, "Optimiser (empty: the planner's)");
  request->add_option("--evals", evals, "Evaluation budget (0: the planner's)");
  request->add_option("--seed", seed, "Seed (0: the planner's)");
  request->add_option("--timeout-s", timeout, "Give up after this long")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    InstallStopHandlers();
    Station station(o);
    if (*watch) return station.Watch(uavs, seconds, StopRequested());
    req.request_id(request_id);
    req.target_offsets_m(offsets);
    req.d_safe_m(d_safe);
    req.d_comm_m(d_comm);
    req.optimizer(optimizer);
    req.budget_evaluations(evals);
    req.seed(seed);
    return station.Request(req, timeout, StopRequested());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "apiary-station: error: %s\n", apiary::kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-station: error: %s\n", e.what());
    return 1;
  }
}
