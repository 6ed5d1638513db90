// fuzz_make_corpus OUT_DIR: writes the seed corpora of the DDS targets, OUT_DIR/<target>/
// <name>.cdr, each the CDR payload of a realistic sample built with the project's own
// conversions (ProblemToMsg, StateToMsg, PlanToMsg, FillResult, Worker::OnBatch, ...) from
// the shipped scenarios. Deterministic: the same files on every run.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "apiary/certificate.hpp"
#include "apiary/config.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "fuzz_support.hpp"
#include "fuzz_v5.hpp"
#include "fuzz_worker.hpp"

using namespace apiary;
namespace msg = apiary::dds::msg;
namespace fs = std::filesystem;

namespace {

fs::path out_dir;
int written = 0;

template <class PubSubType, class Msg>
void Write(const std::string& target, const std::string& name, Msg sample) {
  const fs::path dir = out_dir / target;
  fs::create_directories(dir);
  const std::string bytes = fuzz::Serialize<PubSubType>(sample);
  std::ofstream(dir / (name + ".cdr"), std::ios::binary) << bytes;
  ++written;
}

// A certificate that passed, so that the plans are ones an agent flies.
Certificate Passed(const Scenario& s) {
  Certificate c;
  c.in_model = c.controls_in_bounds = true;
  c.terminal_error_m.assign(s.num_uavs(), 0.01);
  c.max_terminal_error_m = 0.01;
  c.tolerance_m = s.formation_tolerance_m;
  c.d_safe_m = s.d_safe_m;
  c.d_comm_m = s.d_comm_m;
  c.min_pair_m = s.d_safe_m + 1;
  c.max_pair_m = s.d_comm_m - 1;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_corpus OUT_DIR\n");
    return 2;
  }
  out_dir = argv[1];
  const Scenario& v5 = fuzz::V5Scenario();
  const FormationProblem& p = fuzz::V5Problem();

  // EvalProblem_: every shipped scenario, with the kernels a planner may name.
  const std::vector<std::string> scenarios = {"paper_v5", "paper_v5_dsafe5m", "line5", "triangle7",
                                              "grid20"};
  for (const std::string& name : scenarios) {
    const Scenario s = LoadScenarioString(
        fuzz::ReadSourceFile("config/scenarios/" + name + ".yaml"), name + ".yaml");
    Write<msg::EvalProblem_PubSubType>("fuzz_eval_problem", name + "_scalar",
                                       apiary::dds::ProblemToMsg(s, 11, Kernel::kScalar));
  }
  Write<msg::EvalProblem_PubSubType>("fuzz_eval_problem", "paper_v5_sse2",
                                     apiary::dds::ProblemToMsg(v5, 12, Kernel::kSse2));
  Write<msg::EvalProblem_PubSubType>("fuzz_eval_problem", "paper_v5_avx2",
                                     apiary::dds::ProblemToMsg(v5, 13, Kernel::kAvx2));

  // UavState_: each V5 UAV holding at its start, flying plan 1, arrived.
  for (const UavSpec& u : v5.uavs) {
    const std::string id = std::to_string(u.id);
    Write<msg::UavState_PubSubType>(
        "fuzz_uav_state", "holding_" + id,
        apiary::dds::StateToMsg(u.id, 3, 0, u.initial, 0, apiary::dds::kHolding));
    UavState moved = u.initial;
    moved.y += 2000;
    Write<msg::UavState_PubSubType>(
        "fuzz_uav_state", "flying_" + id,
        apiary::dds::StateToMsg(u.id, 40, 10, moved, 1, apiary::dds::kFlying));
    Write<msg::UavState_PubSubType>(
        "fuzz_uav_state", "arrived_" + id,
        apiary::dds::StateToMsg(u.id, 90, 50, moved, 1, apiary::dds::kArrivedPhase));
  }

  // ControlPlan_: a trim plan (and a noisier one) for each UAV, certificate passed.
  const Certificate cert = Passed(v5);
  for (std::uint64_t seed : {1u, 2u}) {
    const Eigen::VectorXd x = fuzz::V5Trim(seed, seed == 1 ? 0.0 : 0.1);
    const Trajectory predicted = p.Simulate(x, ReferenceSteps(v5, p.Decode(x).dt_p_s));
    apiary::dds::PlanContext ctx;
    ctx.job_id = 5;
    ctx.plan_id = 5;
    ctx.start_unix_time_s = 1.7e9;
    ctx.time_scale = 40;
    ctx.certificate = &cert;
    ctx.planned_terminal_error_m.assign(v5.num_uavs(), 0.02);
    for (int i = 0; i < v5.num_uavs(); ++i) {
      Write<msg::ControlPlan_PubSubType>(
          "fuzz_control_plan",
          "plan" + std::to_string(seed) + "_uav" + std::to_string(v5.uavs[i].id),
          apiary::dds::PlanToMsg(p, x, i, predicted, ctx));
    }
  }

  // EvalBatch_ for the fuzz worker's job 7, and the results a worker answers.
  service::Worker worker(fuzz::Options("seed-worker"));
  worker.OnProblem(apiary::dds::ProblemToMsg(v5, 7, Kernel::kScalar));
  for (int count : {1, 2, 4}) {
    msg::EvalBatch_ b;
    b.job_id(7);
    b.batch_id(100 + count);
    b.first_index(static_cast<std::uint32_t>(count * 10));
    b.count(static_cast<std::uint32_t>(count));
    b.dimension(static_cast<std::uint32_t>(p.dimension()));
    for (int k = 0; k < count; ++k) {
      const Eigen::VectorXd x = fuzz::V5Trim(static_cast<std::uint64_t>(k + 1), 0.05 * k);
      b.candidates().insert(b.candidates().end(), x.data(), x.data() + x.size());
    }
    Write<msg::EvalBatch_PubSubType>("fuzz_eval_batch", "batch_" + std::to_string(count), b);
    if (auto r = worker.OnBatch(b)) {
      Write<msg::EvalResult_PubSubType>("fuzz_eval_result", "result_" + std::to_string(count), *r);
    }
  }
  Write<msg::WorkerAnnounce_PubSubType>("fuzz_worker_announce", "ready", worker.Announcement(0));
  Write<msg::WorkerAnnounce_PubSubType>("fuzz_worker_announce", "leaving", worker.Announcement(1));

  // FormationRequest_: the scenario's formation, a wider V with tighter limits, another
  // optimiser and a budget.
  {
    msg::FormationRequest_ r;
    r.request_id(1);
    Write<msg::FormationRequest_PubSubType>("fuzz_formation_request", "defaults", r);
    r.request_id(2);
    for (const UavSpec& u : v5.uavs) {
      for (double v : u.target_offset_m) r.target_offsets_m().push_back(1.1 * v);
    }
    r.d_safe_m(5500);  // a request may tighten the scenario's limits, never loosen them
    r.d_comm_m(44500);
    Write<msg::FormationRequest_PubSubType>("fuzz_formation_request", "wider_v", r);
    r.request_id(3);
    r.optimizer("pso");
    r.budget_evaluations(2000);
    r.seed(9);
    Write<msg::FormationRequest_PubSubType>("fuzz_formation_request", "pso_budget", r);
  }

  // AgentReport_ of every kind, PlannerStatus_ of every phase.
  for (std::uint8_t kind = 0; kind <= 4; ++kind) {
    msg::AgentReport_ r;
    r.uav_id(2);
    r.plan_id(5);
    r.sim_time_s(12.5);
    r.kind(kind);
    r.other_uav_id(kind == 2 || kind == 3 ? 3 : 0);
    r.distance_m(kind == 2 ? 4200 : kind == 3 ? 46000 : 0);
    r.formation_error_m(kind == 4 ? 0.3 : 0);
    r.breaches(kind == 2 || kind == 3 ? 1 : 0);
    r.detail(kind == 1 ? "plan 5 for UAV 2: dt_p_s = 0: must lie in [1, 100]" : "");
    Write<msg::AgentReport_PubSubType>("fuzz_agent_report", "kind" + std::to_string(kind), r);
  }
  for (std::uint8_t phase = 0; phase <= 4; ++phase) {
    msg::PlannerStatus_ s;
    s.job_id(5);
    s.phase(phase);
    s.cycle(12);
    s.evaluations(100000);
    s.evaluations_per_s(25000);
    s.workers(2);
    s.best_j(1234.5);
    s.best_t_s(98.7);
    s.certificate_passed(phase == 3);
    s.message(phase == 4 ? "no holding state from UAV 3 within 10 s" : "optimising");
    Write<msg::PlannerStatus_PubSubType>("fuzz_planner_status", "phase" + std::to_string(phase), s);
  }
  std::printf("fuzz_make_corpus: wrote %d seeds into %s\n", written, out_dir.c_str());
  return 0;
}
