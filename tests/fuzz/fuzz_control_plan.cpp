// libFuzzer target: a ControlPlan_ sample (CDR payload), as an agent of the V5 takes it from
// rt/apiary/uav<ID>/plan (Agent::Impl::OnPlan): CheckPlan against the agent's own scenario
// and id (the UAV the plan names, if it is one of the V5's, else UAV 1), then on success
// the agent's own integration of the plan (agent::Flight on the reference grid), its
// left-the-model test, and the states it would read while flying.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "apiary/certificate.hpp"
#include "apiary/dds/convert.hpp"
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

  std::vector<Control> controls;
  for (std::size_t k = 0; k < p.thrust_n().size(); ++k) {
    controls.push_back({p.thrust_n()[k], p.load_factor()[k], p.roll_rad()[k]});
  }
  std::unique_ptr<agent::Flight> f;
  fuzz::Guard("agent::Flight(accepted plan)", [&] {
    f = std::make_unique<agent::Flight>(s.uavs[index].initial, p.dt_p_s(), controls, s.airframe,
                                        s.objective.limits, ReferenceSteps(s, p.dt_p_s()));
  });
  if (!f) return 0;
  fuzz::NoThrow("agent flying an accepted plan", [&] {
    (void)f->left_model_at();
    const double T = f->duration_s();
    for (double t : {0.0, 0.25 * T, 0.5 * T, T, T + 1}) (void)f->At(t);
    agent::BreachMonitor monitor(p.d_safe_m(), p.d_comm_m());
    monitor.Observe(static_cast<int>(p.centre_uav_id()), 0.5 * (p.d_safe_m() + p.d_comm_m()));
  });
  return 0;
}
