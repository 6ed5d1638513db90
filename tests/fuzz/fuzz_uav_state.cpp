// libFuzzer target: a UavState_ sample (CDR payload), as the planner and the agents take it
// from rt/apiary/uav<ID>/state: CheckState, then on success StateFromMsg into the planner's
// problem (CollectStates -> Job: the state becomes that UAV's start, FormationProblem, a
// few rollouts), and an agent's use of another UAV's state while it flies (OnOther:
// Flight::At at the state's time, the breach monitor).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "apiary/certificate.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "flight.hpp"
#include "fuzz_scenario_use.hpp"
#include "fuzz_support.hpp"
#include "fuzz_v5.hpp"

using namespace apiary;
namespace msg = apiary::dds::msg;

namespace {

// Agent 1 flying a trim plan of the V5 (its own integration, as OnPlan builds it).
const agent::Flight& FlightOfUav1() {
  static const agent::Flight f = [] {
    const FormationProblem& p = fuzz::V5Problem();
    const Eigen::VectorXd x = fuzz::V5Trim();
    const ControlPlan plan = p.Decode(x);
    const Scenario& s = p.scenario();
    return agent::Flight(s.uavs[0].initial, plan.dt_p_s, plan.controls[0], s.airframe,
                         s.objective.limits, ReferenceSteps(s, plan.dt_p_s));
  }();
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Scenario& base = fuzz::V5Scenario();
  const agent::Flight& flight = FlightOfUav1();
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

  // Agent 1, flying plan 1 from simulated time 0, sees another UAV's flying state.
  if (m.plan_id() == 1 && m.phase() != apiary::dds::kHolding) {
    const double t = m.sim_time_s();
    if (t >= 0 && t <= flight.duration_s() + 1e-9) {
      fuzz::NoThrow("agent OnOther", [&] {
        const UavState me = flight.At(t);
        const double d = std::hypot(me.x - m.x_m(), me.y - m.y_m(), me.z - m.z_m());
        agent::BreachMonitor monitor(base.d_safe_m, base.d_comm_m);
        monitor.Observe(static_cast<int>(m.uav_id()), d);
      });
    }
  }
  return 0;
}
