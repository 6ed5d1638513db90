// libFuzzer target: a ControlPlan_ sample (CDR payload), as an agent of the V5 takes it from
// rt/apiary/uav<ID>/plan (Agent::Impl::OnPlan): CheckPlan against the agent's own scenario
// and id (the UAV the plan names, if it is one of the V5's, else UAV 1), the revision rule,
// then on success the agent's own flight of the plan from where it holds (UavFlight on the
// reference grid), its left-the-model test, and the history it reads while flying.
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
#include "fuzz_support.hpp"
#include "fuzz_v5.hpp"

using namespace apiary;
namespace msg = apiary::dds::msg;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Scenario& s = fuzz::V5Scenario();
  msg::ControlPlan_ p;
  if (!fuzz::Deserialize<msg::ControlPlan_PubSubType>(data, size, p)) return 0;
  int index = 0;
  for (int i = 0; i < s.num_uavs(); ++i) {
    if (s.uavs[i].id == static_cast<int>(p.uav_id())) index = i;
  }
  const int uav = s.uavs[index].id;
  if (!fuzz::Check("CheckPlan", [&] { return apiary::dds::CheckPlan(p, s, uav); })) return 0;

  fuzz::NoThrow("CheckRevision", [&] {
    (void)agent::CheckRevision(5, 2, p.job_id(), p.revision(), p.start_sim_time_s(), 0.0);
  });
  TimedPlan plan;
  plan.key = p.plan_id();
  plan.start_s = 0;  // the agent flies only plans that start ahead of it
  plan.dt_p_s = p.dt_p_s();
  for (std::size_t k = 0; k < p.thrust_n().size(); ++k) {
    plan.controls.push_back({p.thrust_n()[k], p.load_factor()[k], p.roll_rad()[k]});
  }
  std::unique_ptr<UavFlight> f;
  fuzz::Guard("UavFlight(accepted plan)", [&] {
    f = std::make_unique<UavFlight>(s, index, s.uavs[index].initial, -1.0);
    f->Schedule(plan);
  });
  if (!f) return 0;
  fuzz::NoThrow("agent flying an accepted plan", [&] {
    agent::StateHistory history(60);
    const double T = plan.end_s();
    f->AdvanceTo(T + 1, [&](double t, const UavState& x) { history.Add(t, x); });
    (void)f->left_model_at();
    for (double t : {0.0, 0.25 * T, 0.5 * T, T, T + 1}) (void)history.At(t);
    agent::BreachMonitor monitor(p.d_safe_m(), p.d_comm_m());
    monitor.Observe(static_cast<int>(p.centre_uav_id()), 0.5 * (p.d_safe_m() + p.d_comm_m()));
  });
  return 0;
}
