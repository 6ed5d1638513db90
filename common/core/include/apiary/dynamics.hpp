// The paper's point-mass dynamics (Yang et al. 2023, Eqs. 1-6), its RK4 step and the model
// limits, written ONCE over the scalar type T.
//
// Every rollout instantiates these templates: the scalar reference (T = double), the SIMD
// batch kernel (T = a GCC vector of doubles, one candidate per lane), the agents' flight,
// and the gradient stage (T = an automatic-differentiation scalar). A change to the model
// is a change to this file only (docs/architecture.md, "change the model").
//
// M is the math policy of T: M::Set(double) -> T, M::SinCos(T, T& s, T& c). StdMath serves
// double and any type whose sin/cos are found by argument-dependent lookup (Eigen's
// AutoDiffScalar, jets); the batch kernel passes its SIMD traits.
//
// Frame: x, y horizontal, z up (m). gamma is the flight-path angle (rad, positive climbing),
// chi the heading from +x towards +y (rad). SI units throughout.
#pragma once

#include <cmath>

namespace apiary::dynamics {

template <class T>
struct StdMath {
  static T Set(double a) { return T(a); }
  static void SinCos(const T& a, T& s, T& c) {
    using std::cos;
    using std::sin;
    s = sin(a);
    c = cos(a);
  }
};

// zeta = [x, y, z, v, gamma, chi] (m, m, m, m/s, rad, rad).
template <class T>
struct State {
  T x{}, y{}, z{}, v{}, gamma{}, chi{};
};

// What the dynamics need of a control u = [F, n, phi] that is constant on a segment; the
// trigonometry of the roll is taken once per segment, not at every RK4 stage.
template <class T>
struct SegmentInput {
  T thrust_over_w;  // F / W (-)
  T n_cos_phi;      // n cos(phi) (-)
  T n_sin_phi;      // n sin(phi) (-)
};

// The airframe's constants as the dynamics use them.
template <class T>
struct Constants {
  T g;            // gravity (m/s^2)
  T drag_over_w;  // 0.5 rho s C_D / W (s^2/m^2): D / W = drag_over_w * v^2
  T inv_weight;   // 1 / W (1/N)
};

template <class M, class T>
SegmentInput<T> MakeSegmentInput(const T& thrust_n, const T& load_factor, const T& roll_rad,
                                 const Constants<T>& k) {
  T s, c;
  M::SinCos(roll_rad, s, c);
  return {thrust_n * k.inv_weight, load_factor * c, load_factor * s};
}

// d(zeta)/dt (Eqs. 1-6). Depends on v, gamma and chi only. Valid while v > 0 and
// |gamma| < pi/2: callers check InsideModel after every step.
template <class M, class T>
State<T> Derivative(const T& v, const T& gamma, const T& chi, const SegmentInput<T>& u,
                    const Constants<T>& k) {
  T sg, cg, sc, cc;
  M::SinCos(gamma, sg, cg);
  M::SinCos(chi, sc, cc);
  const T inv_v = M::Set(1.0) / v;
  State<T> d;
  d.x = v * cg * cc;
  d.y = v * cg * sc;
  d.z = v * sg;
  d.v = k.g * (u.thrust_over_w - k.drag_over_w * v * v - sg);
  d.gamma = k.g * inv_v * (u.n_cos_phi - cg);
  d.chi = k.g * u.n_sin_phi * inv_v / cg;
  return d;
}

namespace detail {
template <class T>
State<T> Stage(const State<T>& s, const T& c, const State<T>& d) {
  State<T> r = s;  // the derivative reads v, gamma and chi only
  r.v = s.v + c * d.v;
  r.gamma = s.gamma + c * d.gamma;
  r.chi = s.chi + c * d.chi;
  return r;
}
template <class M, class T>
State<T> Combine(const State<T>& s, const T& w, const State<T>& k1, const State<T>& k23,
                 const State<T>& k4) {
  // s + h/6 (k1 + 2 (k2 + k3) + k4)
  const T two = M::Set(2.0);
  State<T> n;
  n.x = s.x + w * (k1.x + two * k23.x + k4.x);
  n.y = s.y + w * (k1.y + two * k23.y + k4.y);
  n.z = s.z + w * (k1.z + two * k23.z + k4.z);
  n.v = s.v + w * (k1.v + two * k23.v + k4.v);
  n.gamma = s.gamma + w * (k1.gamma + two * k23.gamma + k4.gamma);
  n.chi = s.chi + w * (k1.chi + two * k23.chi + k4.chi);
  return n;
}
template <class M, class T>
State<T> Sum(const State<T>& a, const State<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z, a.v + b.v, a.gamma + b.gamma, a.chi + b.chi};
}
}  // namespace detail

// One classic fourth-order Runge-Kutta step of length h (s) with the segment's control.
template <class M, class T>
State<T> Rk4Step(const State<T>& s, const SegmentInput<T>& u, const Constants<T>& k, const T& h) {
  const T hh = M::Set(0.5) * h;
  const State<T> k1 = Derivative<M, T>(s.v, s.gamma, s.chi, u, k);
  const State<T> k2 =
      Derivative<M, T>(s.v + hh * k1.v, s.gamma + hh * k1.gamma, s.chi + hh * k1.chi, u, k);
  const State<T> k3 =
      Derivative<M, T>(s.v + hh * k2.v, s.gamma + hh * k2.gamma, s.chi + hh * k2.chi, u, k);
  const State<T> k23 = detail::Sum<M, T>(k2, k3);
  const State<T> k4 =
      Derivative<M, T>(s.v + h * k3.v, s.gamma + h * k3.gamma, s.chi + h * k3.chi, u, k);
  return detail::Combine<M, T>(s, h / M::Set(6.0), k1, k23, k4);
}

// The same step for n independent states (one per UAV) at once, stage by stage across
// them: the same operations per state as Rk4Step, so the same results, with more
// instruction-level parallelism for the SIMD kernels. out may alias s. a, b, c are scratch
// of n states each.
template <class M, class T>
void Rk4StepMany(const State<T>* s, const SegmentInput<T>* u, int n, const Constants<T>& k,
                 const T& h, State<T>* out, State<T>* a, State<T>* b, State<T>* c) {
  const T hh = M::Set(0.5) * h;
  for (int i = 0; i < n; ++i) a[i] = Derivative<M, T>(s[i].v, s[i].gamma, s[i].chi, u[i], k);
  for (int i = 0; i < n; ++i) {
    const State<T> in = detail::Stage(s[i], hh, a[i]);
    b[i] = Derivative<M, T>(in.v, in.gamma, in.chi, u[i], k);
  }
  for (int i = 0; i < n; ++i) {
    const State<T> in = detail::Stage(s[i], hh, b[i]);
    c[i] = Derivative<M, T>(in.v, in.gamma, in.chi, u[i], k);
    b[i] = detail::Sum<M, T>(b[i], c[i]);
  }
  const T w = h / M::Set(6.0);
  for (int i = 0; i < n; ++i) {
    const State<T> in = detail::Stage(s[i], h, c[i]);
    const State<T> k4 = Derivative<M, T>(in.v, in.gamma, in.chi, u[i], k);
    out[i] = detail::Combine<M, T>(s[i], w, a[i], b[i], k4);
  }
}

// The model limits: the equations divide by v and cos(gamma), so a state with v <= v_min
// or |gamma| >= gamma_max has left the model. Written so that NaN is outside too. For
// double this is a bool (as int); for a SIMD type, a lane mask.
template <class T>
auto InsideModel(const T& v, const T& gamma, const T& v_min, const T& gamma_max) {
  return (v > v_min) & (gamma < gamma_max) & (gamma > -gamma_max);
}

// The fraction (0..1) of a step from (v0, g0) to (v1, g1) before the first of the limits
// was crossed, by linear interpolation of the crossing; 0 for a non-finite end state.
// Meaningful only for a step that ended outside the model.
template <class M, class T>
T ExitFraction(const T& v0, const T& g0, const T& v1, const T& g1, const T& v_min,
               const T& gamma_max) {
  const T zero = M::Set(0.0), one = M::Set(1.0);
  T f = one;
  const T fv = (v0 - v_min) / (v0 - v1);
  f = (v1 > v_min) ? f : (fv < f ? fv : f);
  const T a0 = g0 < zero ? -g0 : g0;
  const T a1 = g1 < zero ? -g1 : g1;
  const T fg = (gamma_max - a0) / (a1 - a0);
  f = (a1 < gamma_max) ? f : (fg < f ? fg : f);
  f = f < one ? f : one;
  f = f > zero ? f : zero;
  return ((v1 != v1) | (g1 != g1)) ? zero : f;
}

}  // namespace apiary::dynamics
