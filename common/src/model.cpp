#include "apiary/model.hpp"

#include <cmath>

namespace apiary {

UavState StateDerivative(const UavState& s, const Control& u, const Airframe& a) {
  const double g = a.gravity_mps2;
  const double drag = a.drag_factor() * s.v * s.v;
  const double cg = std::cos(s.gamma), sg = std::sin(s.gamma);
  const double cc = std::cos(s.chi), sc = std::sin(s.chi);
  UavState d;
  d.v = g * ((u.thrust_n - drag) / a.weight_n - sg);
  d.gamma = (g / s.v) * (u.load_factor * std::cos(u.roll_rad) - cg);
  d.chi = g * u.load_factor * std::sin(u.roll_rad) / (s.v * cg);
  d.x = s.v * cg * cc;
  d.y = s.v * cg * sc;
  d.z = s.v * sg;
  return d;
}

namespace {
UavState Axpy(const UavState& s, double h, const UavState& d) {
  return {s.x + h * d.x, s.y + h * d.y,         s.z + h * d.z,
          s.v + h * d.v, s.gamma + h * d.gamma, s.chi + h * d.chi};
}
}  // namespace

UavState Rk4Step(const UavState& s, const Control& u, const Airframe& a, double h) {
  const UavState k1 = StateDerivative(s, u, a);
  const UavState k2 = StateDerivative(Axpy(s, 0.5 * h, k1), u, a);
  const UavState k3 = StateDerivative(Axpy(s, 0.5 * h, k2), u, a);
  const UavState k4 = StateDerivative(Axpy(s, h, k3), u, a);
  const double w = h / 6.0;
  return {s.x + w * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
          s.y + w * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
          s.z + w * (k1.z + 2 * k2.z + 2 * k3.z + k4.z),
          s.v + w * (k1.v + 2 * k2.v + 2 * k3.v + k4.v),
          s.gamma + w * (k1.gamma + 2 * k2.gamma + 2 * k3.gamma + k4.gamma),
          s.chi + w * (k1.chi + 2 * k2.chi + 2 * k3.chi + k4.chi)};
}

}  // namespace apiary
