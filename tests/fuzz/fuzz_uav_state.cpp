// libFuzzer target: a UavState_ sample (CDR payload), as the planner and the agents take it
// from rt/apiary/uav<ID>/state: CheckState, then on success StateFromMsg into the planner's
// problem (CollectStates -> Job: the state becomes that UAV's start, FormationProblem, a
// few rollouts), and an agent's use of another UAV's state while it flies (OnOther: its own
// history at the state's time, the breach monitor).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "apiary/certificate.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary/flight.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "flight.hpp"
#include "fuzz_scenario_use.hpp"
#include "fuzz_support.hpp"
#include "fuzz_v5.hpp"

using namespace apiary;
namespace msg = apiary::dds::msg;

namespace {

// Agent 1's true states while it flies a trim plan of the V5 from t = 0 (its history).
const agent::StateHistory& HistoryOfUav1() {
  static const agent::StateHistory h = [] {
    const FormationProblem& p = fuzz::V5Problem();
    const Eigen::VectorXd x = fuzz::V5Trim();
    const ControlPlan plan = p.Decode(x);
    const Scenario& s = p.scenario();
    agent::StateHistory out(1e6);
    UavFlight f(s, 0, s.uavs[0].initial, 0.0);
    f.Schedule({1, 0.0, plan.dt_p_s, plan.controls[0]});
    f.AdvanceTo(plan.duration_s(), [&](double t, const UavState& st) { out.Add(t, st); });
    return out;
  }();
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Scenario& base = fuzz::V5Scenario();
  const agent::StateHistory& history = HistoryOfUav1();
  msg::UavState_ m;
  if (!fuzz::Deserialize<msg::UavState_PubSubType>(data, size, m)) return 0;
  if (!fuzz::Check("CheckState", [&] { return apiary::dds::CheckState(m); })) return 0;

  // Planner: a holding state on UAV id's topic becomes that UAV's start.
  const UavState st = apiary::dds::StateFromMsg(m);
  Scenario s = base;
  for (UavSpec& u : s.uavs) {
    if (u.id == static_cast<int>(m.uav_id())) u.initial = st;
  }
  std::unique_ptr<FormationProblem> p;
  if (fuzz::Guard("FormationProblem(agents' states)",
                  [&] { p = std::make_unique<FormationProblem>(s, Kernel::kScalar); })) {
    fuzz::RollOutAFew("rollout from an agent's state", *p);
  }

  // Agent 1, flying plan 1 from simulated time 0, sees another UAV's state.
  fuzz::NoThrow("agent OnOther", [&] {
    if (const auto me = history.At(m.sim_time_s())) {
      const double d = std::hypot(me->x - m.x_m(), me->y - m.y_m(), me->z - m.z_m());
      agent::BreachMonitor monitor(base.d_safe_m, base.d_comm_m);
      monitor.Observe(static_cast<int>(m.uav_id()), d);
    }
  });
  return 0;
}
