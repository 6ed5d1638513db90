#include "apiary/model.hpp"

namespace apiary {

using Math = dynamics::StdMath<double>;

dynamics::SegmentInput<double> SegmentInputOf(const Control& u, const Airframe& a) {
  return dynamics::MakeSegmentInput<Math>(u.thrust_n, u.load_factor, u.roll_rad, a.constants());
}

UavState StateDerivative(const UavState& s, const Control& u, const Airframe& a) {
  return dynamics::Derivative<Math>(s.v, s.gamma, s.chi, SegmentInputOf(u, a), a.constants());
}

UavState Rk4Step(const UavState& s, const Control& u, const Airframe& a, double h) {
  return dynamics::Rk4Step<Math>(s, SegmentInputOf(u, a), a.constants(), h);
}

}  // namespace apiary
