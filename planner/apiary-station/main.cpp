// apiary-station: a ground station (roles: station.hpp, recorder.hpp, live_server.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>

#include "apiary/check.hpp"
#include "apiary/config.hpp"
#include "apiary/dds/cli.hpp"
#include "apiary/process/log_sink.hpp"
#include "apiary/process/parse_command_line.hpp"
#include "apiary/process/signals.hpp"
#include "live_server.hpp"
#include "recorder.hpp"
#include "station.hpp"

namespace {

// The domain tap's options, shared by `record` and `serve` (docs/recording.md).
struct TapFlags {
  std::string scenario = APIARY_CONFIG_DIR "/scenarios/paper_v5.yaml";
  std::vector<int> uavs;
  bool farm = false;
};

void AddTapOptions(CLI::App* cmd, TapFlags& f) {
  cmd->add_option("--scenario", f.scenario,
                  "Scenario YAML: its UAV ids, targets and limits, and the airframe the planned "
                  "tracks are flown with ('none': no scenario)")
      ->default_str("config/scenarios/paper_v5.yaml (shipped)");
  cmd->add_option("--uavs", f.uavs,
                  "UAV ids whose state, plan and report topics to read (default: the "
                  "scenario's; more are added when a planner status names them)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("--farm", f.farm,
                "Also read the evaluation batches and results (large: the whole search)");
}

apiary::service::TapOptions MakeTap(const apiary::service::StationOptions& o, const TapFlags& f) {
  apiary::service::TapOptions t;
  t.connection = o;
  t.farm = f.farm;
  t.uavs = f.uavs;
  if (f.scenario != "none") {
    t.scenario = apiary::LoadScenarioFile(f.scenario);
    if (t.uavs.empty()) {
      for (const apiary::UavSpec& u : t.scenario->uavs) t.uavs.push_back(u.id);
    }
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace apiary::service;
  CLI::App app{
      "apiary-station - watch, record or serve a live view of the swarm, or send a formation "
      "request"};
  app.require_subcommand(1);
  // The options of every subcommand may also come after it (apiary-station watch --domain 42).
  app.fallthrough();
  StationOptions o;
  app.add_option("--domain", o.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  apiary::dds::AddConnectionOptions(app, o.network, o.qos, o.security);
  app.add_option("--silence-s", o.silence_s,
                 "Explain on stderr (and on the live page) what may be wrong when nothing has "
                 "come for this long (s), again at 4x, 16x ... that time (0: never)")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();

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

  auto* record = app.add_subcommand(
      "record", "Record every sample of the domain as JSON lines (docs/recording.md)");
  TapFlags record_tap;
  std::string record_file;
  double record_seconds = 0;
  record->add_option("FILE", record_file, "The recording (JSON lines)")->required();
  record->add_option("--seconds", record_seconds, "Stop after this long (0: until interrupted)")
      ->check(CLI::Range(0.0, 1e7))
      ->capture_default_str();
  AddTapOptions(record, record_tap);

  auto* serve = app.add_subcommand(
      "serve", "Serve a live view of the swarm on a web page (docs/live-view.md)");
  TapFlags serve_tap;
  ServeOptions so;
  int queue_kb = static_cast<int>(so.client_queue_bytes / 1024);
  serve->add_option("--port", so.port, "TCP port (0: any free one, printed)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  serve->add_option("--bind", so.bind, "Address to listen on (loopback by default)")
      ->check(CLI::ValidIPV4)
      ->capture_default_str();
  serve
      ->add_option("--client-queue-kb", queue_kb,
                   "A client's unsent data at most (KB); a client that falls further behind "
                   "is dropped")
      ->check(CLI::Range(16, 1048576))
      ->capture_default_str();
  serve->add_option("--max-clients", so.max_clients, "Connections at once")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  serve->add_option("--seconds", so.seconds, "Stop after this long (0: until interrupted)")
      ->check(CLI::Range(0.0, 1e7))
      ->capture_default_str();
  AddTapOptions(serve, serve_tap);
  if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary-station"))
    return *code;
  try {
    InstallStopHandlers();
    LogToStderr("apiary-station");
    if (*record)
      return Record(MakeTap(o, record_tap), record_file, record_seconds, StopRequested());
    if (*serve) {
      so.client_queue_bytes = static_cast<std::size_t>(queue_kb) * 1024;
      return Serve(MakeTap(o, serve_tap), so, StopRequested());
    }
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
