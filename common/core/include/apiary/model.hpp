// The paper's 3-D point-mass UAV model (Yang et al. 2023, Eqs. 1-7).
//
// Frame: x, y horizontal, z up (m). Angles in rad: gamma is the flight-path angle
// (positive climbing), chi the heading measured from +x towards +y. SI units throughout.
#pragma once

#include <array>
#include <cmath>

#include "apiary/dynamics.hpp"

namespace apiary {

// Airframe and atmosphere (Section 4 of the paper).
struct Airframe {
  double gravity_mps2 = 9.81;
  double air_density_kgpm3 = 1.29;
  double wing_area_m2 = 21.5;
  double drag_coefficient = 0.08;
  double weight_n = 5000.0;

  // Drag D = 0.5 rho s C_D v^2 (N) is drag_factor() * v^2.
  double drag_factor() const { return 0.5 * air_density_kgpm3 * wing_area_m2 * drag_coefficient; }
  // The constants as the dynamics use them (dynamics.hpp).
  dynamics::Constants<double> constants() const {
    return {gravity_mps2, drag_factor() / weight_n, 1.0 / weight_n};
  }
};

// zeta = [x, y, z, v, gamma, chi] (m, m, m, m/s, rad, rad).
using UavState = dynamics::State<double>;

// u = [F, n, phi]: thrust (N), load factor (-), roll (rad).
struct Control {
  double thrust_n = 0;
  double load_factor = 0;
  double roll_rad = 0;
};

// Box bounds on every control of every segment (Table 5).
struct ControlBounds {
  Control lower{1.0, -10.0, -1.5707963267948966};
  Control upper{200000.0, 20.0, 1.5707963267948966};
};

// Convenience forms of dynamics.hpp for one UAV in double precision (the same templates).
// Time derivative of the state (Eqs. 1-6). Valid only while v > 0 and |gamma| < pi/2;
// callers check the model limits (dynamics::InsideModel).
UavState StateDerivative(const UavState& s, const Control& u, const Airframe& a);

// The velocity vector (m/s) of speed v, flight-path angle gamma and heading chi: the
// position rates of Eqs. 1-3.
inline std::array<double, 3> VelocityVector(double v, double gamma, double chi) {
  const double cg = std::cos(gamma);
  return {v * cg * std::cos(chi), v * cg * std::sin(chi), v * std::sin(gamma)};
}
inline std::array<double, 3> VelocityVector(const UavState& s) {
  return VelocityVector(s.v, s.gamma, s.chi);
}

// One classic fourth-order Runge-Kutta step of length h (s) with constant control.
UavState Rk4Step(const UavState& s, const Control& u, const Airframe& a, double h);

// The segment input of a control, for repeated steps with the same control.
dynamics::SegmentInput<double> SegmentInputOf(const Control& u, const Airframe& a);

}  // namespace apiary
