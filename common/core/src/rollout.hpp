// The one rollout: every candidate of the formation problem is scored by this template,
// whatever evaluates it.
//
// V is a lane policy: V::Vec holds V::kWidth candidates (lanes), one per SIMD lane; the
// scalar reference is the same code with one lane of double (ScalarLanes below), the batch
// kernels instantiate it with __m128d / __m256d / __m512d traits in their own translation
// units (batch_kernel_*.cpp). V supplies Set, Load, Store, Sqrt, SinCos, Any, AndNot and
// StoreMask. The dynamics come from dynamics.hpp, the only place they are written.
//
// A lane that leaves the model is frozen at the state of the step where it left and stops
// accumulating; when every lane has left, the group stops early. The Recorder (lane 0 only,
// for Simulate) sees every grid point.
#pragma once

// std::vector<__m512d> drops the intrinsic types' may_alias attribute (GCC warns); the
// vectors here are only ever accessed as their own type, so nothing depends on it.
#pragma GCC diagnostic ignored "-Wignored-attributes"

#include <algorithm>
#include <cmath>
#include <vector>

#include "apiary/dynamics.hpp"
#include "apiary/problem.hpp"
#include "apiary/scenario.hpp"

namespace apiary::detail {

// The end of a rollout, from its running sums to the Objective.
struct RolloutTotals {
  double dt_p;           // segment length (s)
  double h;              // RK4 step (s)
  int steps_done;        // steps completed inside the model
  bool in_model;         // never left it
  double sum_collision;  // sum over grid points of the pair terms, first point at half weight
  double sum_comm;
  double last_collision;  // the terms at the last grid point (to halve its weight)
  double last_comm;
  // For a rollout that left the model: the fraction (0..1) of the last, failing step
  // before the first limit was crossed (dynamics::ExitFraction).
  double exit_fraction = 0;
};

// x, y, z: the UAVs' final positions (m); v, gamma, chi: their final speeds and angles
// (used only with TerminalVelocity::kMatch).
Objective FinishObjective(const Scenario& sc, const RolloutTotals& t, const double* x,
                          const double* y, const double* z, const double* v, const double* gamma,
                          const double* chi);

// One lane of double: the scalar reference.
struct ScalarLanes {
  using Vec = double;
  static constexpr int kWidth = 1;
  static double Set(double a) { return a; }
  static double Load(const double* p) { return *p; }
  static void Store(double* p, double a) { *p = a; }
  static double Sqrt(double a) { return std::sqrt(a); }
  static void SinCos(double a, double& s, double& c) {
    s = std::sin(a);
    c = std::cos(a);
  }
  static bool Any(bool m) { return m; }
  static bool AndNot(bool a, bool b) { return a && !b; }
  static void StoreMask(long long* p, bool m) { *p = m ? -1 : 0; }
};

// Nothing recorded: the optimiser's path.
struct NoRecorder {
  static constexpr bool kActive = false;
  void Sample(double, const std::vector<UavState>&) {}
  void Pair(double) {}
};

template <class V, class Recorder = NoRecorder>
void Rollout(const Scenario& sc, const double* candidates, int count, Objective* out, int substeps,
             Recorder* rec = nullptr) {
  using Vec = typename V::Vec;
  using S = dynamics::State<Vec>;
  constexpr int W = V::kWidth;
  const int N = sc.num_uavs();
  const int np = sc.cptd.segments;
  const int D = sc.dimension();
  const dynamics::Constants<Vec> K{V::Set(sc.airframe.gravity_mps2),
                                   V::Set(sc.airframe.drag_factor() / sc.airframe.weight_n),
                                   V::Set(1.0 / sc.airframe.weight_n)};
  const Vec VMIN = V::Set(sc.objective.limits.v_min_mps);
  const Vec GMAX = V::Set(sc.objective.limits.gamma_max_rad);
  const double ds = sc.d_safe_m, dc = sc.d_comm_m;
  const Vec DS = V::Set(ds), DC = V::Set(dc), DS2 = V::Set(ds * ds), DC2 = V::Set(dc * dc);
  const Vec ZERO = V::Set(0.0), ONE = V::Set(1.0), HALF = V::Set(0.5);

  std::vector<S> s(N), next(N), ka(N), kb(N), kc(N);
  std::vector<dynamics::SegmentInput<Vec>> seg(N);
  std::vector<UavState> lane0(Recorder::kActive ? N : 0);
  alignas(64) double lane[W];

  for (int g0 = 0; g0 < count; g0 += W) {
    const int lanes = std::min(W, count - g0);
    auto col = [&](int l) { return g0 + std::min(l, lanes - 1); };  // pad with the last candidate
    auto gather = [&](int row) {
      for (int l = 0; l < W; ++l) lane[l] = candidates[static_cast<std::size_t>(col(l)) * D + row];
      return V::Load(lane);
    };
    auto record = [&](double t) {
      if constexpr (Recorder::kActive) {
        for (int i = 0; i < N; ++i) {
          lane0[i] = {s[i].x, s[i].y, s[i].z, s[i].v, s[i].gamma, s[i].chi};
        }
        rec->Sample(t, lane0);
      }
    };
    const Vec dt = gather(D - 1);
    const Vec h = dt / V::Set(static_cast<double>(substeps));
    for (int i = 0; i < N; ++i) {
      const UavState& s0 = sc.uavs[i].initial;
      s[i] = {V::Set(s0.x), V::Set(s0.y),     V::Set(s0.z),
              V::Set(s0.v), V::Set(s0.gamma), V::Set(s0.chi)};
    }
    // Sum over pairs of max(0, d_safe - d) and max(0, d - d_comm) at one grid time. The
    // square root is taken only where a constraint is touched (or when recording).
    auto pair_terms = [&](Vec& col_out, Vec& comm_out) {
      col_out = ZERO;
      comm_out = ZERO;
      for (int i = 0; i < N; ++i) {
        for (int j = i + 1; j < N; ++j) {
          const Vec dx = s[i].x - s[j].x, dy = s[i].y - s[j].y, dz = s[i].z - s[j].z;
          const Vec d2 = dx * dx + dy * dy + dz * dz;
          if constexpr (Recorder::kActive) rec->Pair(std::sqrt(d2));
          const auto near = d2 < DS2;
          const auto far = d2 > DC2;
          if (V::Any(near | far)) {
            const Vec d = V::Sqrt(d2);
            col_out = near ? col_out + (DS - d) : col_out;
            comm_out = far ? comm_out + (d - DC) : comm_out;
          }
        }
      }
    };
    Vec collision, comm;
    pair_terms(collision, comm);
    record(0.0);
    // Trapezoid rule: half weight at both ends, full weight inside.
    Vec sum_col = HALF * collision, sum_comm = HALF * comm;
    Vec last_col = collision, last_comm = comm;
    Vec steps = ZERO;
    Vec exit_fraction = ZERO;
    auto alive = ZERO == ZERO;  // all lanes inside the model
    int steps_done0 = 0;

    for (int p = 0; p < np && V::Any(alive); ++p) {
      for (int i = 0; i < N; ++i) {
        const int base = (i * np + p) * 3;
        seg[i] = dynamics::MakeSegmentInput<V>(gather(base), gather(base + 1), gather(base + 2), K);
      }
      for (int k = 0; k < substeps; ++k) {
        auto ok = alive;
        Vec fexit = ONE;  // fraction of this step before a limit was crossed (lanes that fail)
        dynamics::Rk4StepMany<V>(s.data(), seg.data(), N, K, h, next.data(), ka.data(), kb.data(),
                                 kc.data());
        for (int i = 0; i < N; ++i) {
          const S& nx = next[i];
          const auto uav_ok = dynamics::InsideModel(nx.v, nx.gamma, VMIN, GMAX);
          const auto fails = V::AndNot(alive, uav_ok);
          if (V::Any(fails)) {
            const Vec f = dynamics::ExitFraction<V>(s[i].v, s[i].gamma, nx.v, nx.gamma, VMIN, GMAX);
            fexit = fails ? (f < fexit ? f : fexit) : fexit;
          }
          // Frozen lanes keep their state: the rollout of a lane stops where it left.
          s[i].x = alive ? nx.x : s[i].x;
          s[i].y = alive ? nx.y : s[i].y;
          s[i].z = alive ? nx.z : s[i].z;
          s[i].v = alive ? nx.v : s[i].v;
          s[i].gamma = alive ? nx.gamma : s[i].gamma;
          s[i].chi = alive ? nx.chi : s[i].chi;
          ok = ok & uav_ok;
        }
        exit_fraction = V::AndNot(alive, ok) ? fexit : exit_fraction;
        alive = ok;
        if (!V::Any(alive)) break;
        steps = alive ? steps + ONE : steps;
        Vec tc, tm;
        pair_terms(tc, tm);
        sum_col = alive ? sum_col + tc : sum_col;
        sum_comm = alive ? sum_comm + tm : sum_comm;
        last_col = alive ? tc : last_col;
        last_comm = alive ? tm : last_comm;
        ++steps_done0;
        if constexpr (Recorder::kActive) {
          double h0;
          V::Store(&h0, h);  // lane 0 (the recorder is used with one lane)
          record(steps_done0 * h0);
        }
      }
    }
    // Per lane: one finish for every kernel.
    alignas(64) double a_dt[W], a_h[W], a_steps[W], a_sc[W], a_sm[W], a_lc[W], a_lm[W], a_fx[W];
    alignas(64) long long a_alive[W];
    V::Store(a_dt, dt);
    V::Store(a_h, h);
    V::Store(a_steps, steps);
    V::Store(a_sc, sum_col);
    V::Store(a_sm, sum_comm);
    V::Store(a_lc, last_col);
    V::Store(a_lm, last_comm);
    V::Store(a_fx, exit_fraction);
    V::StoreMask(a_alive, alive);
    std::vector<double> fx(static_cast<std::size_t>(N) * W), fy(fx.size()), fz(fx.size()),
        fv(fx.size()), fg(fx.size()), fc(fx.size());
    for (int i = 0; i < N; ++i) {
      V::Store(fx.data() + i * W, s[i].x);
      V::Store(fy.data() + i * W, s[i].y);
      V::Store(fz.data() + i * W, s[i].z);
      V::Store(fv.data() + i * W, s[i].v);
      V::Store(fg.data() + i * W, s[i].gamma);
      V::Store(fc.data() + i * W, s[i].chi);
    }
    std::vector<double> px(N), py(N), pz(N), pv(N), pg(N), pc(N);
    for (int l = 0; l < lanes; ++l) {
      for (int i = 0; i < N; ++i) {
        px[i] = fx[i * W + l];
        py[i] = fy[i * W + l];
        pz[i] = fz[i * W + l];
        pv[i] = fv[i * W + l];
        pg[i] = fg[i * W + l];
        pc[i] = fc[i * W + l];
      }
      const RolloutTotals t{a_dt[l],         a_h[l],  static_cast<int>(a_steps[l]),
                            a_alive[l] != 0, a_sc[l], a_sm[l],
                            a_lc[l],         a_lm[l], a_alive[l] != 0 ? 0.0 : a_fx[l]};
      out[g0 + l] =
          FinishObjective(sc, t, px.data(), py.data(), pz.data(), pv.data(), pg.data(), pc.data());
    }
  }
}

}  // namespace apiary::detail
