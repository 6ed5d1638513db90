// The batch rollout, written once over a SIMD traits type V (included by the per-ISA
// translation units, which are compiled with that ISA's flags).
//
// V::Vec is a GCC vector of V::kWidth doubles (__m512d, __m256d, __m128d all are), so the
// arithmetic below is plain operators; V supplies broadcast, sqrt, sincos and a mask test.
// Lanes are candidates. A lane that leaves the model is frozen at the state of the step
// where it left (as the scalar rollout stops there) and stops accumulating; when every
// lane has left, the group stops early.
#pragma once

// std::vector<__m512d> drops the intrinsic types' may_alias attribute (GCC warns); the
// vectors here are only ever accessed as their own type, so nothing depends on it.
#pragma GCC diagnostic ignored "-Wignored-attributes"

#include <algorithm>
#include <cmath>
#include <vector>

#include "batch_kernel.hpp"
#include "rollout_common.hpp"

namespace apiary::detail {

template <class V>
void BatchRollout(const Scenario& sc, const double* candidates, int count, Objective* out) {
  using Vec = typename V::Vec;
  constexpr int W = V::kWidth;
  const int N = sc.num_uavs();
  const int np = sc.cptd.segments;
  const int k_sub = sc.cptd.substeps;
  const int D = sc.dimension();
  const Vec G = V::Set(sc.airframe.gravity_mps2);
  const Vec KD = V::Set(sc.airframe.drag_factor() / sc.airframe.weight_n);
  const double inv_w = 1.0 / sc.airframe.weight_n;
  const Vec VMIN = V::Set(sc.objective.limits.v_min_mps);
  const Vec GMAX = V::Set(sc.objective.limits.gamma_max_rad);
  const Vec NGMAX = V::Set(-sc.objective.limits.gamma_max_rad);
  const double ds = sc.d_safe_m, dc = sc.d_comm_m;
  const Vec DS = V::Set(ds), DC = V::Set(dc), DS2 = V::Set(ds * ds), DC2 = V::Set(dc * dc);
  const Vec ZERO = V::Set(0.0), ONE = V::Set(1.0), HALF = V::Set(0.5), TWO = V::Set(2.0);
  const Vec SIX = V::Set(6.0);

  // State of every UAV, one vector (of lanes) per variable.
  std::vector<Vec> x(N), y(N), z(N), v(N), g(N), c(N);
  std::vector<Vec> fw(N), ncos(N), nsin(N);
  // Stage buffers.
  std::vector<Vec> sx(N), sy(N), sz(N), sv(N), sg(N), sch(N);
  std::vector<Vec> ax(N), ay(N), az(N), av(N), ag(N), ac(N);  // k1
  std::vector<Vec> bx(N), by(N), bz(N), bv(N), bg(N), bc(N);  // k2 + k3
  alignas(64) double lane[W];

  for (int g0 = 0; g0 < count; g0 += W) {
    const int lanes = std::min(W, count - g0);
    auto col = [&](int l) { return g0 + std::min(l, lanes - 1); };  // pad with the last candidate
    auto gather = [&](int row) {
      for (int l = 0; l < W; ++l) lane[l] = candidates[static_cast<std::size_t>(col(l)) * D + row];
      return V::Load(lane);
    };
    const Vec dt = gather(D - 1);
    const Vec h = dt / V::Set(static_cast<double>(k_sub));
    const Vec hh = HALF * h;
    const Vec w6 = h / SIX;
    for (int i = 0; i < N; ++i) {
      const UavState& s0 = sc.uavs[i].initial;
      x[i] = V::Set(s0.x);
      y[i] = V::Set(s0.y);
      z[i] = V::Set(s0.z);
      v[i] = V::Set(s0.v);
      g[i] = V::Set(s0.gamma);
      c[i] = V::Set(s0.chi);
    }
    Vec collision = ZERO, comm = ZERO;
    auto pair_terms = [&](Vec& col_out, Vec& comm_out) {
      col_out = ZERO;
      comm_out = ZERO;
      for (int i = 0; i < N; ++i) {
        for (int j = i + 1; j < N; ++j) {
          const Vec dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
          const Vec d2 = dx * dx + dy * dy + dz * dz;
          const auto near = d2 < DS2;
          const auto far = d2 > DC2;
          if (V::Any(near | far)) {  // the square root only where a constraint is touched
            const Vec d = V::Sqrt(d2);
            col_out = near ? col_out + (DS - d) : col_out;
            comm_out = far ? comm_out + (d - DC) : comm_out;
          }
        }
      }
    };
    pair_terms(collision, comm);
    Vec sum_col = HALF * collision, sum_comm = HALF * comm;
    Vec last_col = collision, last_comm = comm;
    Vec steps = ZERO;
    Vec exit_fraction = ZERO;
    auto alive = ZERO == ZERO;  // all lanes inside the model

    for (int p = 0; p < np && V::Any(alive); ++p) {
      for (int i = 0; i < N; ++i) {
        Vec f, n, phi;
        for (int l = 0; l < W; ++l) {
          lane[l] = candidates[static_cast<std::size_t>(col(l)) * D + (i * np + p) * 3] * inv_w;
        }
        f = V::Load(lane);
        n = gather((i * np + p) * 3 + 1);
        phi = gather((i * np + p) * 3 + 2);
        Vec sp, cp;
        V::SinCos(phi, sp, cp);
        fw[i] = f;
        ncos[i] = n * cp;
        nsin[i] = n * sp;
      }
      for (int k = 0; k < k_sub; ++k) {
        // Four RK4 stages; stage s evaluates the derivative at base + coef * k_{s-1}.
        for (int stage = 0; stage < 4; ++stage) {
          for (int i = 0; i < N; ++i) {
            // The derivative does not depend on position: only v, gamma, chi are staged.
            Vec pv, pg, pc;
            if (stage == 0) {
              pv = v[i], pg = g[i], pc = c[i];
            } else {
              const Vec hc = stage == 3 ? h : hh;
              pv = v[i] + hc * sv[i];
              pg = g[i] + hc * sg[i];
              pc = c[i] + hc * sch[i];
            }
            Vec sgm, cgm, schi, cchi;
            V::SinCos(pg, sgm, cgm);
            V::SinCos(pc, schi, cchi);
            const Vec inv_v = ONE / pv;
            const Vec dxv = pv * cgm * cchi;
            const Vec dyv = pv * cgm * schi;
            const Vec dzv = pv * sgm;
            const Vec dvv = G * (fw[i] - KD * pv * pv - sgm);
            const Vec dgv = G * inv_v * (ncos[i] - cgm);
            const Vec dcv = G * nsin[i] * inv_v / cgm;
            sx[i] = dxv, sy[i] = dyv, sz[i] = dzv, sv[i] = dvv, sg[i] = dgv, sch[i] = dcv;
            if (stage == 0) {
              ax[i] = dxv, ay[i] = dyv, az[i] = dzv, av[i] = dvv, ag[i] = dgv, ac[i] = dcv;
            } else if (stage == 1) {
              bx[i] = dxv, by[i] = dyv, bz[i] = dzv, bv[i] = dvv, bg[i] = dgv, bc[i] = dcv;
            } else if (stage == 2) {
              bx[i] = bx[i] + dxv, by[i] = by[i] + dyv, bz[i] = bz[i] + dzv;
              bv[i] = bv[i] + dvv, bg[i] = bg[i] + dgv, bc[i] = bc[i] + dcv;
            } else {
              // x + h/6 (k1 + 2 (k2 + k3) + k4), as the scalar rollout.
              ax[i] = ax[i] + TWO * bx[i] + dxv, ay[i] = ay[i] + TWO * by[i] + dyv;
              az[i] = az[i] + TWO * bz[i] + dzv, av[i] = av[i] + TWO * bv[i] + dvv;
              ag[i] = ag[i] + TWO * bg[i] + dgv, ac[i] = ac[i] + TWO * bc[i] + dcv;
            }
          }
        }
        auto ok = alive;
        Vec fexit = ONE;  // fraction of this step before a limit was crossed (lanes that fail)
        for (int i = 0; i < N; ++i) {
          const Vec v_before = v[i], g_before = g[i];
          // Frozen lanes keep their state: the scalar rollout stops where it left the model.
          x[i] = alive ? x[i] + w6 * ax[i] : x[i];
          y[i] = alive ? y[i] + w6 * ay[i] : y[i];
          z[i] = alive ? z[i] + w6 * az[i] : z[i];
          v[i] = alive ? v[i] + w6 * av[i] : v[i];
          g[i] = alive ? g[i] + w6 * ag[i] : g[i];
          c[i] = alive ? c[i] + w6 * ac[i] : c[i];
          const auto v_ok = v[i] > VMIN;
          const auto g_ok = (g[i] < GMAX) & (g[i] > NGMAX);
          const auto uav_ok = v_ok & g_ok;  // false for NaN too
          if (V::Any(alive & ~uav_ok)) {    // as detail::ExitFraction, per lane
            const Vec a0 = g_before < ZERO ? -g_before : g_before, a1 = g[i] < ZERO ? -g[i] : g[i];
            Vec f = ONE;
            const Vec fv = (v_before - VMIN) / (v_before - v[i]);
            f = v_ok ? f : (fv < f ? fv : f);
            const auto a_ok = a1 < GMAX;
            const Vec fg = (GMAX - a0) / (a1 - a0);
            f = a_ok ? f : (fg < f ? fg : f);
            f = f < ONE ? f : ONE;
            f = f > ZERO ? f : ZERO;
            const auto nan = (v[i] != v[i]) | (g[i] != g[i]);
            f = nan ? ZERO : f;
            const auto fails = alive & ~uav_ok;
            fexit = fails ? (f < fexit ? f : fexit) : fexit;
          }
          ok = ok & uav_ok;
        }
        exit_fraction = (alive & ~ok) ? fexit : exit_fraction;
        alive = ok;
        if (!V::Any(alive)) break;
        steps = alive ? steps + ONE : steps;
        Vec tc, tm;
        pair_terms(tc, tm);
        sum_col = alive ? sum_col + tc : sum_col;
        sum_comm = alive ? sum_comm + tm : sum_comm;
        last_col = alive ? tc : last_col;
        last_comm = alive ? tm : last_comm;
      }
    }
    // Per lane: the same finish as the scalar rollout.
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
    std::vector<double> fx(static_cast<std::size_t>(N) * W), fy(fx.size()), fz(fx.size());
    for (int i = 0; i < N; ++i) {
      V::Store(fx.data() + i * W, x[i]);
      V::Store(fy.data() + i * W, y[i]);
      V::Store(fz.data() + i * W, z[i]);
    }
    std::vector<double> px(N), py(N), pz(N);
    for (int l = 0; l < lanes; ++l) {
      for (int i = 0; i < N; ++i) {
        px[i] = fx[i * W + l];
        py[i] = fy[i * W + l];
        pz[i] = fz[i * W + l];
      }
      const RolloutTotals t{a_dt[l],         a_h[l],  static_cast<int>(a_steps[l]),
                            a_alive[l] != 0, a_sc[l], a_sm[l],
                            a_lc[l],         a_lm[l], a_alive[l] != 0 ? 0.0 : a_fx[l]};
      out[g0 + l] = FinishObjective(sc, t, px.data(), py.data(), pz.data());
    }
  }
}

}  // namespace apiary::detail
