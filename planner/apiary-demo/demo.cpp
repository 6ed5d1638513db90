#include "demo.hpp"

#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <thread>

#include "apiary/flight.hpp"

#include "apiary/app/runs.hpp"
#include "apiary/config.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary/process/child_process.hpp"
#include "apiary_msgsPubSubTypes.h"

namespace apiary::service {

using namespace apiary::dds;
using namespace std::chrono_literals;

void RegisterDemoOptions(CLI::App& app, DemoOptions& o) {
  app.add_option("--scenario", o.scenario_file, "Scenario YAML")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--workers", o.workers, "Worker processes")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  app.add_option("--worker-threads", o.worker_threads, "Threads per worker")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id for the whole swarm")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--time-scale", o.time_scale,
                 "Simulated seconds per wall second (default above 10 UAVs: 2)")
      ->check(CLI::Range(0.1, 10000.0))
      ->each([&o](const std::string&) { o.time_scale_given = true; })
      ->capture_default_str();
  app.add_option("--timeout-s", o.timeout_s, "Give up after this many wall seconds")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str();
  app.add_option("--logs", o.logs, "Directory for the processes' logs")->capture_default_str();
  app.add_option("--output", o.output, "The planner's plan file")->capture_default_str();
  app.add_option("--security", o.security,
                 "DDS Security: auto (a fresh deployment for this run, removed after it; plain "
                 "mode above 30 UAVs, docs/scenarios.md), off (plain mode, insecure), or a "
                 "deployment DIR from scripts/apiary-security.sh")
      ->capture_default_str();
  app.add_option("--planner-arg", o.planner_args,
                 "Extra argument for apiary-planner (repeatable), e.g. --planner-arg=--cycles=100");
  app.add_option("--agent-arg", o.agent_args,
                 "Extra argument for every apiary-agent (repeatable), e.g. --agent-arg=--drop=0.1");
  app.add_option("--disturbance", o.disturbance,
                 "The agents' disturbances: none, moderate or strong (docs/closed-loop.md)")
      ->check(CLI::IsMember({"none", "moderate", "strong"}))
      ->capture_default_str();
  app.add_option("--seed", o.seed, "Seed of the disturbances")->capture_default_str();
  app.add_option("--deadline-s", o.deadline_s,
                 "The planner's deadline: its first plan starts this many wall seconds after "
                 "the agents' states are in (default above 10 UAVs: 60, above 30: 150)")
      ->check(CLI::Range(0.05, 3600.0))
      ->each([&o](const std::string&) { o.deadline_given = true; })
      ->capture_default_str();
  app.add_option("--replan-period-s", o.replan_period_s,
                 "The planner's revisions (simulated s between them; 0: open loop)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
}

std::string DemoOptions::FitToSwarm(int num_uavs) {
  if (num_uavs <= kLargeSwarm) return "";
  std::string changed;
  if (!time_scale_given) {
    time_scale = 2;
    changed += " time scale 2;";
  }
  if (!deadline_given) {
    deadline_s = num_uavs <= 30 ? 60 : 150;
    changed += " deadline " + std::to_string(static_cast<int>(deadline_s)) + " s;";
  }
  const bool has_timeout =
      std::any_of(planner_args.begin(), planner_args.end(),
                  [](const std::string& a) { return a.rfind("--state-timeout-s", 0) == 0; });
  if (!has_timeout) {
    // Discovery of N^2 state readers: 10 s was too short for 50 agents here.
    const int t = num_uavs <= 30 ? 60 : 180;
    planner_args.insert(planner_args.begin(), "--state-timeout-s=" + std::to_string(t));
    changed += " the planner waits up to " + std::to_string(t) + " s for the states;";
  }
  const bool has_rate = std::any_of(agent_args.begin(), agent_args.end(), [](const std::string& a) {
    return a.rfind("--rate-hz", 0) == 0;
  });
  if (!has_rate) {
    // N^2 state samples: 10 per simulated second each loaded 2 cores past use at 50 UAVs.
    const int hz = std::max(1, 100 / num_uavs);
    agent_args.insert(agent_args.begin(), "--rate-hz=" + std::to_string(hz));
    changed += " agents publish " + std::to_string(hz) + " states per simulated s;";
  }
  const bool has_nice = std::any_of(agent_args.begin(), agent_args.end(),
                                    [](const std::string& a) { return a.rfind("--nice", 0) == 0; });
  if (!has_nice) {
    // The agents stand for other machines: on this one they yield to the planner.
    agent_args.insert(agent_args.begin(), "--nice=10");
    changed += " agents at nice 10;";
  }
  if (security == "auto" && num_uavs > 30) {
    security = "off";
    changed += " DDS Security off (50 secured agents: 39 gave no fresh state within 180 s here);";
  }
  if (changed.empty()) return "";
  changed.pop_back();
  return "demo: " + std::to_string(num_uavs) + " UAVs, above " + std::to_string(kLargeSwarm) +
         " (docs/scenarios.md):" + changed + "\n";
}

std::vector<std::string> DemoOutcome::OutOfTolerance() const {
  std::vector<std::string> out;
  for (const auto& [id, r] : arrived) {
    auto t = true_error_m.find(id);
    const double e = t != true_error_m.end() ? t->second : r.formation_error_m();
    if (!(e <= tolerance_m)) {
      char b[96];
      std::snprintf(b, sizeof b, "UAV %d (%.4g m)", id, e);
      out.push_back(b);
    }
  }
  return out;
}

std::string DemoOutcome::ReadTruth(const std::string& logs, int centre_id,
                                   const std::map<int, std::array<double, 3>>& offsets) {
  struct Row {
    double t;
    std::array<double, 3> p;
    unsigned long long plan;
    std::array<double, 3> vel;  // the velocity vector (m/s)
  };
  std::map<int, std::vector<Row>> rows;
  for (const auto& [id, off] : offsets) {
    const std::string file = logs + "/truth" + std::to_string(id) + ".csv";
    std::FILE* f = std::fopen(file.c_str(), "r");
    if (!f) return "cannot read " + file;
    char line[512];
    if (!std::fgets(line, sizeof line, f)) {
      std::fclose(f);
      return file + " is empty";
    }
    Row r;
    double v, g, c;
    while (std::fgets(line, sizeof line, f)) {
      if (std::sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%llu", &r.t, &r.p[0], &r.p[1], &r.p[2], &v,
                      &g, &c, &r.plan) == 8) {
        r.vel = VelocityVector(v, g, c);
        rows[id].push_back(r);
      }
    }
    std::fclose(f);
  }
  // The manoeuvre: from the first plan's start to its end (the last step of a plan).
  double t0 = 0, t1 = 0;
  std::map<int, Row> end;
  for (auto& [id, v] : rows) {
    auto first = std::find_if(v.begin(), v.end(), [](const Row& r) { return r.plan != 0; });
    auto final = std::find_if(v.rbegin(), v.rend(), [](const Row& r) { return r.plan != 0; });
    if (first == v.end()) return "UAV " + std::to_string(id) + " never flew a plan";
    // The step that ends the plan is the first holding one after it.
    const auto after = final.base();
    end[id] = after != v.end() ? *after : *final;
    t0 = std::max(t0, first->t);
    t1 = t1 == 0 ? end[id].t : std::min(t1, end[id].t);
  }
  const Row& m = end.at(centre_id);
  for (const auto& [id, r] : end) {
    const auto& off = offsets.at(id);
    true_error_m[id] =
        std::hypot(r.p[0] - m.p[0] - off[0], r.p[1] - m.p[1] - off[1], r.p[2] - m.p[2] - off[2]);
    true_velocity_error_mps[id] =
        std::hypot(r.vel[0] - m.vel[0], r.vel[1] - m.vel[1], r.vel[2] - m.vel[2]);
  }
  // Pair distances on a 0.05 s grid, each UAV interpolated between its own steps.
  auto at = [](const std::vector<Row>& v, double t) {
    auto it =
        std::lower_bound(v.begin(), v.end(), t, [](const Row& r, double x) { return r.t < x; });
    if (it == v.begin()) return it->p;
    if (it == v.end()) return v.back().p;
    const Row &b = *it, &a = *(it - 1);
    const double f = (t - a.t) / (b.t - a.t);
    return std::array<double, 3>{a.p[0] + f * (b.p[0] - a.p[0]), a.p[1] + f * (b.p[1] - a.p[1]),
                                 a.p[2] + f * (b.p[2] - a.p[2])};
  };
  true_min_pair_m = std::numeric_limits<double>::infinity();
  true_max_pair_m = 0;
  for (double t = t0; t <= t1 + 1e-9; t += 0.05) {
    std::vector<std::array<double, 3>> p;
    for (const auto& [id, v] : rows) p.push_back(at(v, t));
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double d = std::hypot(p[i][0] - p[j][0], p[i][1] - p[j][1], p[i][2] - p[j][2]);
        true_min_pair_m = std::min(true_min_pair_m, d);
        true_max_pair_m = std::max(true_max_pair_m, d);
      }
  }
  return "";
}

bool DemoOutcome::ok() const {
  const bool true_breach =
      !true_error_m.empty() && (true_min_pair_m < d_safe_m || true_max_pair_m > d_comm_m);
  bool velocity_ok = true;
  if (velocity_match)
    for (const auto& [id, e] : true_velocity_error_mps)
      velocity_ok = velocity_ok && e <= velocity_tolerance_mps;
  return !failed && done && rejections.empty() && breaches.empty() && !true_breach &&
         static_cast<int>(arrived.size()) == num_uavs && OutOfTolerance().empty() && velocity_ok;
}

void DemoOutcome::Print(std::FILE* f) const {
  const DemoOutcome& out = *this;
  std::fprintf(f, "\n=== Apiary demo summary (%s) ===\n", out.scenario_name.c_str());
  if (done) {
    std::fprintf(
        f,
        "plan: T = %.3f s, J = %.6g (J1 = %.6g, J2 = %.6g, J3 = %.6g), certified formation error "
        "%.4g m\n",
        done->best_t_s(), done->best_j(), done->best_j1(), done->best_j2(), done->best_j3(),
        done->formation_error_m());
    std::fprintf(
        f,
        "planner: %llu evaluations, %.0f evaluations/s, %s; rejected samples %llu, re-sent "
        "chunks %llu\n",
        static_cast<unsigned long long>(done->evaluations()), done->evaluations_per_s(),
        done->message().c_str(), static_cast<unsigned long long>(done->rejected_samples()),
        static_cast<unsigned long long>(done->resent_chunks()));
  }
  if (done) {
    std::fprintf(f,
                 "certificate: %s; worst UAV %.4g m, pair distances %.1f .. %.1f m (continuous "
                 "time); global search's T %.3f s before refinement\n",
                 done->certificate_passed() ? "passed" : "FAILED", done->certified_error_m(),
                 done->certified_min_pair_m(), done->certified_max_pair_m(), done->search_t_s());
  }
  std::fprintf(f, "terminal formation error per UAV (m; tolerance %.4g m):\n", tolerance_m);
  std::fprintf(f,
               "  UAV   planned (accurate model)   certified (reference)   flown (agent's "
               "view)   flown (true)\n");
  double worst = 0;
  for (const auto& [id, r] : arrived) {
    auto p = plans.find(id);
    const double planned = p == plans.end() ? -1 : p->second.planned_terminal_error_m();
    const double certified = p == plans.end() ? -1 : p->second.certified_terminal_error_m();
    auto t = true_error_m.find(id);
    const double truth = t == true_error_m.end() ? -1 : t->second;
    const double flown = t == true_error_m.end() ? r.formation_error_m() : truth;
    std::fprintf(f, "  %3d   %24.4g   %21.4g   %20.4g   %12.4g%s\n", id, planned, certified,
                 r.formation_error_m(), truth, flown <= tolerance_m ? "" : "  OUT");
    worst = std::max(worst, flown);
  }
  if (!true_error_m.empty()) {
    std::fprintf(
        f, "true pair distances over the manoeuvre: %.1f .. %.1f m (d_safe %g, d_comm %g)%s\n",
        true_min_pair_m, true_max_pair_m, d_safe_m, d_comm_m,
        true_min_pair_m < d_safe_m || true_max_pair_m > d_comm_m ? "  BREACH" : "");
  }
  if (!true_velocity_error_mps.empty()) {
    int worst_id = 0;
    double worst_v = -1;
    for (const auto& [id, e] : true_velocity_error_mps)
      if (e > worst_v) worst_v = e, worst_id = id;
    if (velocity_match) {
      std::fprintf(f,
                   "true terminal velocities: worst |V_i - V_centre| %.4g m/s (UAV %d; matched, "
                   "tolerance %.4g m/s)%s\n",
                   worst_v, worst_id, velocity_tolerance_mps,
                   worst_v <= velocity_tolerance_mps ? "" : "  OUT");
    } else {
      std::fprintf(f,
                   "true terminal velocities: worst |V_i - V_centre| %.4g m/s (UAV %d; free, as in "
                   "the paper: holding, the formation drifts apart at up to that)\n",
                   worst_v, worst_id);
    }
  }
  if (last) {
    std::fprintf(f, "closed loop: %u revision%s published, the last took %.3f s to plan; %s\n",
                 last->revision(), last->revision() == 1 ? "" : "s", last->revision_wall_s(),
                 last->message().c_str());
  }
  for (const auto& [id, r] : arrived) {
    std::fprintf(f, "agent %d: arrived at t = %.2f s, %u breaches seen\n", id, r.sim_time_s(),
                 r.breaches());
  }
  for (const auto& r : rejections)
    std::fprintf(f, "agent %u REJECTED the plan: %s\n", r.uav_id(), r.detail().c_str());
  for (const auto& r : breaches) {
    std::fprintf(f, "agent %u saw a %s breach with UAV %u at t = %.2f s (%.1f m)\n", r.uav_id(),
                 r.kind() == kSafeBreach ? "d_safe" : "d_comm", r.other_uav_id(), r.sim_time_s(),
                 r.distance_m());
  }
  std::fprintf(
      f,
      "breaches seen by the agents: %zu; agents arrived: %zu of %d; worst terminal formation "
      "error %.4g m (flown, true where known)\n",
      breaches.size(), arrived.size(), out.num_uavs, worst);
  const std::vector<std::string> outside = OutOfTolerance();
  if (!outside.empty()) {
    std::string list;
    for (const auto& u : outside) list += (list.empty() ? "" : ", ") + u;
    std::fprintf(f, "FAILED: flown terminal error above the tolerance of %.4g m: %s\n", tolerance_m,
                 list.c_str());
  }
  if (failed) std::fprintf(f, "FAILED: %s\n", why.c_str());
  std::fprintf(f, "demo: %s\n", ok() ? "OK" : "FAILED");
}

namespace {

// The deployment the demo's processes use: "" for plain mode.
class Deployment {
 public:
  Deployment(const std::string& choice, const Scenario& sc, int workers, const std::string& logs) {
    std::vector<std::string> identities{"planner", "station"};
    std::string uavs, names;
    for (const UavSpec& u : sc.uavs) {
      uavs += (uavs.empty() ? "" : ",") + std::to_string(u.id);
      identities.push_back("agent" + std::to_string(u.id));
    }
    for (int w = 1; w <= workers; ++w) {
      names += (names.empty() ? "" : ",") + WorkerName(w);
      identities.push_back("worker-" + WorkerName(w));
    }
    if (choice == "off") return;
    if (choice == "auto") {
      std::string tmpl = std::filesystem::temp_directory_path() / "apiary-demo-pki.XXXXXX";
      if (!mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary directory");
      temp_ = tmpl;
      dir_ = temp_ + "/deployment";
      std::vector<std::string> argv{APIARY_SCRIPTS_DIR "/apiary-security.sh", "create", dir_,
                                    "--uavs", uavs};
      if (!names.empty()) argv.insert(argv.end(), {"--workers", names});
      ChildProcess pki("apiary-security", argv, logs + "/security.log");
      // openssl makes every identity: ~0.5 s each here, more under load.
      const auto give_up = std::chrono::steady_clock::now() + 60s +
                           std::chrono::seconds(2 * static_cast<long>(identities.size()));
      while (!pki.Exited() && std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(20ms);
      }
      if (!pki.Exited()) pki.Stop();
      if (pki.exit_code() != 0) {
        throw std::runtime_error("--security auto: scripts/apiary-security.sh failed (see " + logs +
                                 "/security.log)");
      }
    } else {
      dir_ = choice;
    }
    for (const std::string& id : identities) {
      if (!std::filesystem::is_directory(dir_ + "/" + id)) {
        throw std::runtime_error("--security = '" + choice + "': no identity '" + id +
                                 "' in it: issue one with scripts/apiary-security.sh issue " +
                                 choice + " ROLE NAME");
      }
    }
  }
  ~Deployment() {
    std::error_code ignored;
    if (!temp_.empty()) std::filesystem::remove_all(temp_, ignored);
  }
  Deployment(const Deployment&) = delete;
  Deployment& operator=(const Deployment&) = delete;

  static std::string WorkerName(int w) { return "worker" + std::to_string(w); }
  bool on() const { return !dir_.empty(); }
  const std::string& dir() const { return dir_; }
  // The identity directory of one process, "" in plain mode.
  std::string Of(const std::string& identity) const {
    return on() ? dir_ + "/" + identity : std::string();
  }
  // "--security DIR" for a child, or nothing in plain mode.
  std::vector<std::string> Args(const std::string& identity) const {
    if (!on()) return {};
    return {"--security", Of(identity)};
  }

 private:
  std::string dir_, temp_;
};

void Append(std::vector<std::string>& to, const std::vector<std::string>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

}  // namespace

DemoOutcome Demo::Run(const std::atomic<bool>& stop) {
  const std::string fitted = o_.FitToSwarm(LoadScenarioFile(o_.scenario_file).num_uavs());
  if (!fitted.empty()) std::printf("%s", fitted.c_str());
  const std::string& scenario_file = o_.scenario_file;
  const int workers = o_.workers, domain = o_.domain, worker_threads = o_.worker_threads;
  const double time_scale = o_.time_scale, timeout_s = o_.timeout_s;
  const std::string &logs = o_.logs, &output = o_.output;
  const std::vector<std::string>& planner_args = o_.planner_args;
  DemoOutcome out;
  std::vector<std::unique_ptr<ChildProcess>> agents, farm;
  std::unique_ptr<ChildProcess> planner;
  const Scenario sc = LoadScenarioFile(scenario_file);
  out.scenario_name = sc.name;
  out.num_uavs = sc.num_uavs();
  out.tolerance_m = sc.formation_tolerance_m;
  out.velocity_match = sc.terminal_velocity == TerminalVelocity::kMatch;
  out.velocity_tolerance_mps = sc.velocity_tolerance_mps;
  out.d_safe_m = sc.d_safe_m;
  out.d_comm_m = sc.d_comm_m;
  // One clock for the swarm: its epoch 2 s from now, when every UAV is at its start state.
  char epoch[32];
  std::snprintf(epoch, sizeof epoch, "%.3f", UnixNow() + 2.0);
  const std::string scale = std::to_string(time_scale);
  std::vector<std::string> clock{"--sim-epoch", epoch, "--time-scale", scale};
  const std::string bin = ExecutableDir();
  app::MakeDirectories(logs, "--logs");
  // The plan file's folder too (the default out/ exists nowhere in a fresh clone's folder).
  if (const auto slash = output.find_last_of('/'); slash != std::string::npos && slash > 0)
    app::MakeDirectories(output.substr(0, slash), "--output");
  const std::string dom = std::to_string(domain);
  std::printf(
      "demo: scenario %s, %d UAVs, %d worker%s, domain %d (loopback), time scale %g, %s, "
      "disturbances %s (seed %llu), logs in %s/\n",
      sc.name.c_str(), out.num_uavs, workers, workers == 1 ? "" : "s", domain, time_scale,
      o_.replan_period_s > 0 ? "closed loop" : "open loop", o_.disturbance.c_str(),
      static_cast<unsigned long long>(o_.seed), logs.c_str());
  const Deployment security(o_.security, sc, workers, logs);
  if (security.on()) {
    std::printf("demo: DDS Security on (authentication, access control, encryption): %s\n",
                o_.security == "auto" ? "a fresh deployment for this run" : security.dir().c_str());
  } else {
    std::printf(
        "demo: DDS Security OFF: plain mode, anyone on the network can read and forge "
        "samples\n");
  }
  std::fflush(stdout);
  // Our own participant first, so the agents' transient-local reports reach us.
  std::map<int, std::unique_ptr<SampleQueue<msg::AgentReport_>>> reports;
  std::map<int, std::unique_ptr<SampleQueue<msg::ControlPlan_>>> plans;
  SampleQueue<msg::PlannerStatus_> status;
  Node node({domain, Network::kLoopback, "", "demo-monitor", security.Of("station")});
  for (const UavSpec& u : sc.uavs) {
    reports[u.id] = std::make_unique<SampleQueue<msg::AgentReport_>>();
    node.Reader<msg::AgentReport_PubSubType>(ReportTopic(u.id), kReportReader, reports[u.id].get());
    plans[u.id] = std::make_unique<SampleQueue<msg::ControlPlan_>>();
    node.Reader<msg::ControlPlan_PubSubType>(PlanTopic(u.id), kLatchedReader, plans[u.id].get());
  }
  node.Reader<msg::PlannerStatus_PubSubType>(kStatusTopic, kLatchedReader, &status);

  const std::string wall = std::to_string(static_cast<int>(timeout_s));
  for (const UavSpec& u : sc.uavs) {
    const std::string id = std::to_string(u.id);
    std::vector<std::string> args{bin + "/apiary-agent",
                                  "--scenario",
                                  scenario_file,
                                  "--uav",
                                  id,
                                  "--domain",
                                  dom,
                                  "--exit-after-arrival",
                                  "--max-wall-s",
                                  wall,
                                  "--start-sim-s",
                                  "0",
                                  "--disturbance",
                                  o_.disturbance,
                                  "--disturbance-seed",
                                  std::to_string(o_.seed),
                                  "--truth-log",
                                  logs + "/truth" + id + ".csv"};
    Append(args, clock);
    Append(args, security.Args("agent" + id));
    Append(args, o_.agent_args);
    agents.push_back(
        std::make_unique<ChildProcess>("agent " + id, args, logs + "/agent" + id + ".log"));
  }
  for (int w = 1; w <= workers; ++w) {
    const std::string name = Deployment::WorkerName(w);
    std::vector<std::string> args{
        bin + "/apiary-worker",        "--name", name, "--domain", dom, "--threads",
        std::to_string(worker_threads)};
    Append(args, security.Args("worker-" + name));
    farm.push_back(std::make_unique<ChildProcess>(name, args, logs + "/" + name + ".log"));
  }
  std::vector<std::string> pargs{bin + "/apiary-planner",
                                 "--scenario",
                                 scenario_file,
                                 "--domain",
                                 dom,
                                 "--replan-period-s",
                                 std::to_string(o_.replan_period_s),
                                 "--deadline-s",
                                 std::to_string(o_.deadline_s),
                                 "--min-workers",
                                 std::to_string(workers),
                                 "--output",
                                 output,
                                 "--progress",
                                 "never",
                                 "--threads",
                                 "1"};
  Append(pargs, clock);
  Append(pargs, security.Args("planner"));
  pargs.insert(pargs.end(), planner_args.begin(), planner_args.end());
  planner = std::make_unique<ChildProcess>("planner", pargs, logs + "/planner.log");

  const auto t0 = std::chrono::steady_clock::now();
  auto last_line = std::chrono::steady_clock::now();
  while (!stop) {
    while (auto s = status.TryPop()) {
      if (s->phase() == kDone) out.done = *s;
      if (out.done && (s->phase() == kRevised || s->phase() == kComplete)) out.last = *s;
      if (s->phase() == kFailed) {
        out.failed = true;
        out.why = "planner: " + s->message();
      }
      // A progress line every 5 s of wall time.
      if (s->phase() == kOptimising && std::chrono::steady_clock::now() - last_line > 5s) {
        last_line = std::chrono::steady_clock::now();
        std::printf("demo: planner cycle %u, best J %.6g, %.0f evaluations/s, %u workers\n",
                    s->cycle(), s->best_j(), s->evaluations_per_s(), s->workers());
        std::fflush(stdout);
      }
    }
    for (auto& [id, q] : plans) {
      while (auto p = q->TryPop()) out.plans[id] = *p;
    }
    for (auto& [id, q] : reports) {
      while (auto r = q->TryPop()) {
        if (r->kind() == kArrived) out.arrived[id] = *r;
        if (r->kind() == kSafeBreach || r->kind() == kCommBreach) out.breaches.push_back(*r);
        if (r->kind() == kPlanRejected) out.rejections.push_back(*r);
      }
    }
    if (out.failed || !out.rejections.empty()) break;
    if (planner->Exited() && planner->exit_code() != 0 && !out.done) {
      out.failed = true;
      out.why = "apiary-planner exited with status " + std::to_string(planner->exit_code()) +
                " (see " + logs + "/planner.log)";
      break;
    }
    if (out.done && static_cast<int>(out.arrived.size()) == out.num_uavs) break;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(timeout_s)) {
      out.failed = true;
      out.why = "timed out after " + std::to_string(timeout_s) + " s (" +
                std::to_string(out.arrived.size()) + " of " + std::to_string(out.num_uavs) +
                " agents out.arrived)";
      break;
    }
    std::this_thread::sleep_for(20ms);
  }
  // The planner's last word on the manoeuvre (its revisions), briefly.
  for (int k = 0; k < 50 && out.done && !(out.last && out.last->phase() == kComplete); ++k) {
    while (auto s = status.TryPop()) {
      if (s->phase() == kRevised || s->phase() == kComplete) out.last = *s;
    }
    std::this_thread::sleep_for(20ms);
  }
  for (auto& p : farm) p->Stop();
  for (auto& p : agents) p->Stop();
  planner->Stop();
  if (static_cast<int>(out.arrived.size()) == out.num_uavs) {
    std::map<int, std::array<double, 3>> offsets;
    for (const UavSpec& u : sc.uavs) offsets[u.id] = u.target_offset_m;
    if (const std::string why = out.ReadTruth(logs, sc.uavs[sc.centre_index].id, offsets);
        !why.empty()) {
      out.true_error_m.clear();
      out.true_velocity_error_mps.clear();
      std::printf("demo: no ground truth: %s\n", why.c_str());
    }
  }
  return out;
}

}  // namespace apiary::service
