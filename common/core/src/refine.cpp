// Minimum-T continuation with Levenberg-Marquardt repairs (refine.hpp), and the
// constructive start built on the same rollouts (construct.hpp). Only Eigen (with
// unsupported/Eigen/AutoDiff) and std; no output. Threads only over independent UAVs
// (RefineSettings::threads, ConstructSettings::threads), so no result depends on them; no
// clock in any decision but the anytime deadline (RefineSettings::stop_at).
#include "apiary/refine.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <type_traits>
#include <vector>

#include <Eigen/Cholesky>
#include <unsupported/Eigen/AutoDiff>

#include "apiary/construct.hpp"
#include "apiary/dynamics.hpp"
#include "apiary/rng.hpp"

namespace apiary {
namespace {

namespace dyn = apiary::dynamics;

// Fixed-max-size derivative (no heap) for up to 64 local variables; dynamic fallback.
using DerFixed = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 64, 1>;
using AdFixed = Eigen::AutoDiffScalar<DerFixed>;
using AdDyn = Eigen::AutoDiffScalar<Eigen::VectorXd>;
// Exactly 16 local variables (n_p = 5, the shipped scenarios): fixed size, unrolled.
using Der16 = Eigen::Matrix<double, 16, 1>;
using Ad16 = Eigen::AutoDiffScalar<Der16>;

constexpr int kQ = 5;        // recorded per grid point: x, y, z, v, gamma
constexpr double kL = 1000;  // length unit of formation and pair residuals (km)
constexpr double kVs = 100;  // speed unit of the speed residuals
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Layout {
  int N = 0, np = 0, k = 0, G = 0, nl = 0, centre = 0, n = 0;
  int threads = 1;  // UAV rollouts in parallel (each UAV's is independent of the others)
  int col(int i, int seg, int c) const { return (i * np + seg) * 3 + c; }
  int dt_col() const { return n - 1; }
  int seg_of(int g) const { return (g - 1) / k; }  // segment of grid point g >= 1
};

// One UAV's rollout: val[g*kQ + q], der[(g*kQ + q)*nl + j] (local j: 3 n_p controls, dt_p);
// the heading only at the end (the terminal velocity), chi_der[j] its derivatives.
struct UavTraj {
  std::vector<double> val, der;
  double chi_end = 0;
  std::vector<double> chi_der;
};

// Math policy (dynamics.hpp's M) for an AutoDiffScalar: one sincos of the value serves
// both results (StdMath would evaluate sin and cos of an AD number separately).
template <class T>
struct AdMath {
  static T Set(double a) { return T(a); }
  static void SinCos(const T& a, T& s, T& c) {
    const double sv = std::sin(a.value()), cv = std::cos(a.value());
    s = T(sv, cv * a.derivatives());
    c = T(cv, -sv * a.derivatives());
  }
};

template <class T>
using MathOf = std::conditional_t<std::is_same_v<T, double>, dyn::StdMath<double>, AdMath<T>>;

template <class T, class Make, class Var>
bool RolloutT(const Scenario& sc, const Layout& L, int i, const double* local, UavTraj& out,
              bool with_der, Make mk, Var var) {
  using M = MathOf<T>;
  const Airframe& a = sc.airframe;
  const dyn::Constants<T> K{mk(a.gravity_mps2), mk(a.drag_factor() / a.weight_n),
                            mk(1.0 / a.weight_n)};
  const UavState& s0 = sc.uavs[i].initial;
  dyn::State<T> s{mk(s0.x), mk(s0.y), mk(s0.z), mk(s0.v), mk(s0.gamma), mk(s0.chi)};
  const T dt = var(local[L.nl - 1], L.nl - 1);
  const T h = dt / static_cast<double>(L.k);
  const double vmin = sc.objective.limits.v_min_mps, gmax = sc.objective.limits.gamma_max_rad;
  out.val.assign(static_cast<size_t>(L.G + 1) * kQ, 0.0);
  if (with_der) out.der.assign(static_cast<size_t>(L.G + 1) * kQ * L.nl, 0.0);
  auto record = [&](int g) -> bool {
    const T* q[kQ] = {&s.x, &s.y, &s.z, &s.v, &s.gamma};
    bool ok = true;
    for (int c = 0; c < kQ; ++c) {
      double v;
      if constexpr (std::is_same_v<T, double>) {
        v = *q[c];
      } else {
        v = q[c]->value();
        if (with_der) {
          const auto& d = q[c]->derivatives();
          double* dst = &out.der[(static_cast<size_t>(g) * kQ + c) * L.nl];
          for (int j = 0; j < d.size(); ++j) dst[j] = d[j];
        }
      }
      out.val[static_cast<size_t>(g) * kQ + c] = v;
      ok = ok && std::isfinite(v);
    }
    const double v = out.val[static_cast<size_t>(g) * kQ + 3];
    const double ga = out.val[static_cast<size_t>(g) * kQ + 4];
    return ok && dyn::InsideModel(v, ga, vmin, gmax);
  };
  record(0);
  int g = 0;
  for (int p = 0; p < L.np; ++p) {
    const T F = var(local[3 * p], 3 * p);
    const T n = var(local[3 * p + 1], 3 * p + 1);
    const T phi = var(local[3 * p + 2], 3 * p + 2);
    const dyn::SegmentInput<T> u = dyn::MakeSegmentInput<M>(F, n, phi, K);
    for (int st = 0; st < L.k; ++st) {
      s = dyn::Rk4Step<M>(s, u, K, h);
      if (!record(++g)) return false;
    }
  }
  if constexpr (std::is_same_v<T, double>) {
    out.chi_end = s.chi;
  } else {
    out.chi_end = s.chi.value();
    if (with_der) {
      const auto& d = s.chi.derivatives();
      out.chi_der.assign(static_cast<size_t>(L.nl), 0.0);
      for (int j = 0; j < d.size(); ++j) out.chi_der[j] = d[j];
    }
  }
  return std::isfinite(out.chi_end);
}

// A UAV's terminal velocity vector V = v (cos g cos c, cos g sin c, sin g) and its partials
// by v, gamma and chi (the matched-velocity residuals of the refinement and the solo solve).
struct TerminalVel {
  double val[3], dv[3], dg[3], dc[3];
};
TerminalVel TerminalVelocityOf(const UavTraj& t, int G) {
  const double v = t.val[static_cast<size_t>(G) * kQ + 3];
  const double ga = t.val[static_cast<size_t>(G) * kQ + 4], ch = t.chi_end;
  const double cg = std::cos(ga), sg = std::sin(ga), cc = std::cos(ch), sc = std::sin(ch);
  return {{v * cg * cc, v * cg * sc, v * sg},
          {cg * cc, cg * sc, sg},
          {-v * sg * cc, -v * sg * sc, v * cg},
          {-v * cg * sc, v * cg * cc, 0}};
}

bool RolloutUav(const Scenario& sc, const Layout& L, int i, const double* local, UavTraj& out,
                bool with_der) {
  if (!with_der)
    return RolloutT<double>(
        sc, L, i, local, out, false, [](double v) { return v; }, [](double v, int) { return v; });
  const int nl = L.nl;
  if (nl == 16)
    return RolloutT<Ad16>(
        sc, L, i, local, out, true, [](double v) { return Ad16(v, Der16::Zero()); },
        [](double v, int j) { return Ad16(v, 16, j); });
  if (nl <= 64)
    return RolloutT<AdFixed>(
        sc, L, i, local, out, true, [nl](double v) { return AdFixed(v, DerFixed::Zero(nl)); },
        [nl](double v, int j) { return AdFixed(v, nl, j); });
  return RolloutT<AdDyn>(
      sc, L, i, local, out, true, [nl](double v) { return AdDyn(v, Eigen::VectorXd::Zero(nl)); },
      [nl](double v, int j) { return AdDyn(v, nl, j); });
}

bool RolloutAll(const Scenario& sc, const Layout& L, const Eigen::VectorXd& x,
                std::vector<UavTraj>& trajs, bool with_der) {
  trajs.resize(L.N);
  auto one = [&](int i, std::vector<double>& local) {
    for (int j = 0; j < 3 * L.np; ++j) local[j] = x[i * 3 * L.np + j];
    local[L.nl - 1] = x[L.dt_col()];
    return RolloutUav(sc, L, i, local.data(), trajs[i], with_der);
  };
  const int nt = std::max(1, std::min(L.threads, L.N / 4));
  if (nt == 1) {
    std::vector<double> local(L.nl);
    for (int i = 0; i < L.N; ++i)
      if (!one(i, local)) return false;
    return true;
  }
  std::vector<char> ok(L.N, 1);
  std::vector<std::thread> pool;
  for (int t = 0; t < nt; ++t)
    pool.emplace_back([&, t] {
      std::vector<double> local(L.nl);
      for (int i = t; i < L.N; i += nt) ok[i] = one(i, local);
    });
  for (auto& th : pool) th.join();
  return std::all_of(ok.begin(), ok.end(), [](char c) { return c != 0; });
}

// G = J^T J for a J whose rows are sparse (a row touches one or two UAVs' columns): each
// row's outer product over its nonzeros only.
Eigen::MatrixXd SparseGram(const Eigen::MatrixXd& J) {
  const Eigen::Index n = J.cols();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> R = J;
  std::vector<Eigen::Index> nz;
  for (Eigen::Index r = 0; r < R.rows(); ++r) {
    nz.clear();
    const double* row = R.row(r).data();
    for (Eigen::Index c = 0; c < n; ++c)
      if (row[c] != 0.0) nz.push_back(c);
    for (Eigen::Index a : nz) {
      const double va = row[a];
      for (Eigen::Index b : nz) G(b, a) += va * row[b];
    }
  }
  return G;
}

// Constraint levels used by the repairs (with margins) and by the final check (none).
struct Limits {
  double d_lo, d_hi, v_lo, g_hi;
};

// The residual system of one point: r (formation rows first, then active hinges) and,
// with derivatives, J over all n columns of x (unscaled).
struct System {
  bool ok = false;
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  double formation_m = 0;   // worst UAV |p_i - p_m - r_i| (m)
  double velocity_mps = 0;  // worst UAV |V_i - V_m| with matched terminal velocities (m/s)
  double pair_viol_m = 0, speed_viol_mps = 0, gamma_viol_rad = 0;  // worst hinge (own unit)
};

System Build(const Scenario& sc, const Layout& L, const Limits& lim, const Eigen::VectorXd& x,
             bool with_der, std::vector<UavTraj>& t) {
  System S;
  if (!RolloutAll(sc, L, x, t, with_der)) return S;
  S.ok = true;
  const int G = L.G, nl = L.nl, m = L.centre;
  auto V = [&](int i, int g, int q) { return t[i].val[static_cast<size_t>(g) * kQ + q]; };
  auto D = [&](int i, int g, int q) { return &t[i].der[(static_cast<size_t>(g) * kQ + q) * nl]; };
  std::vector<double> rv;
  std::vector<double> rows;  // row-major, n per row
  const int n = L.n;
  auto new_row = [&]() -> double* {
    rows.resize(rows.size() + n, 0.0);
    return &rows[rows.size() - n];
  };
  // d row += w * d(q of UAV i at g)
  auto add = [&](double* row, int i, int g, int q, double w) {
    const double* d = D(i, g, q);
    const int s = g == 0 ? -1 : L.seg_of(g);
    for (int p = 0; p <= s; ++p)
      for (int c = 0; c < 3; ++c) row[L.col(i, p, c)] += w * d[3 * p + c];
    row[L.dt_col()] += w * d[nl - 1];
  };
  for (int i = 0; i < L.N; ++i) {
    if (i == m) continue;
    double e2 = 0;
    for (int q = 0; q < 3; ++q) {
      const double e = V(i, G, q) - V(m, G, q) - sc.uavs[i].target_offset_m[q];
      e2 += e * e;
      rv.push_back(e / kL);
      if (with_der) {
        double* row = new_row();
        add(row, i, G, q, 1.0 / kL);
        add(row, m, G, q, -1.0 / kL);
      }
    }
    S.formation_m = std::max(S.formation_m, std::sqrt(e2));
  }
  if (sc.terminal_velocity == TerminalVelocity::kMatch) {
    // tau (V_i - V_m) / L: a velocity error weighs as the distance it opens in tau seconds.
    const double w = sc.objective.velocity_weight_s / kL;
    auto add_chi = [&](double* row, int i, double wc) {
      const double* d = t[i].chi_der.data();
      for (int p = 0; p < L.np; ++p)
        for (int c = 0; c < 3; ++c) row[L.col(i, p, c)] += wc * d[3 * p + c];
      row[L.dt_col()] += wc * d[nl - 1];
    };
    const TerminalVel vm = TerminalVelocityOf(t[m], G);
    for (int i = 0; i < L.N; ++i) {
      if (i == m) continue;
      const TerminalVel vi = TerminalVelocityOf(t[i], G);
      double e2 = 0;
      for (int q = 0; q < 3; ++q) {
        const double e = vi.val[q] - vm.val[q];
        e2 += e * e;
        rv.push_back(w * e);
        if (with_der) {
          double* row = new_row();
          add(row, i, G, 3, w * vi.dv[q]);
          add(row, i, G, 4, w * vi.dg[q]);
          add_chi(row, i, w * vi.dc[q]);
          add(row, m, G, 3, -w * vm.dv[q]);
          add(row, m, G, 4, -w * vm.dg[q]);
          add_chi(row, m, -w * vm.dc[q]);
        }
      }
      S.velocity_mps = std::max(S.velocity_mps, std::sqrt(e2));
    }
  }
  for (int g = 1; g <= G; ++g) {
    for (int i = 0; i < L.N; ++i) {
      for (int j = i + 1; j < L.N; ++j) {
        double dv[3], d2 = 0;
        for (int q = 0; q < 3; ++q) {
          dv[q] = V(i, g, q) - V(j, g, q);
          d2 += dv[q] * dv[q];
        }
        const double d = std::sqrt(d2);
        double sign = 0, a = 0;
        if (d < lim.d_lo) {
          a = (lim.d_lo - d) / kL;
          sign = -1;
        } else if (d > lim.d_hi) {
          a = (d - lim.d_hi) / kL;
          sign = 1;
        }
        if (sign == 0) continue;
        S.pair_viol_m = std::max(S.pair_viol_m, a * kL);
        rv.push_back(a);
        if (with_der) {
          double* row = new_row();
          for (int q = 0; q < 3; ++q) {
            const double w = sign * dv[q] / (d * kL);
            add(row, i, g, q, w);
            add(row, j, g, q, -w);
          }
        }
      }
      const double v = V(i, g, 3), ga = V(i, g, 4);
      if (v < lim.v_lo) {
        S.speed_viol_mps = std::max(S.speed_viol_mps, lim.v_lo - v);
        rv.push_back((lim.v_lo - v) / kVs);
        if (with_der) add(new_row(), i, g, 3, -1.0 / kVs);
      }
      if (std::abs(ga) > lim.g_hi) {
        S.gamma_viol_rad = std::max(S.gamma_viol_rad, std::abs(ga) - lim.g_hi);
        rv.push_back(std::abs(ga) - lim.g_hi);
        if (with_der) add(new_row(), i, g, 4, ga > 0 ? 1.0 : -1.0);
      }
    }
  }
  S.r = Eigen::Map<Eigen::VectorXd>(rv.data(), static_cast<Eigen::Index>(rv.size()));
  if (with_der)
    S.J = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        rows.data(), static_cast<Eigen::Index>(rv.size()), n);
  return S;
}

// Full check without margins (pairs, limits and formation on every grid point).
struct Check {
  bool finite = false;
  double formation = kInf, min_pair = 0, max_pair = 0, min_v = 0, max_gamma = 0;
  double velocity = kInf;  // worst |V_i - V_m| at T (measured always)
};

Check FullCheck(const Scenario& sc, const Layout& L, const Eigen::VectorXd& x) {
  Check c;
  std::vector<UavTraj> t;
  if (!RolloutAll(sc, L, x, t, false)) return c;
  c.finite = true;
  auto V = [&](int i, int g, int q) { return t[i].val[static_cast<size_t>(g) * kQ + q]; };
  c.formation = 0;
  for (int i = 0; i < L.N; ++i) {
    double e2 = 0;
    for (int q = 0; q < 3; ++q) {
      const double e = V(i, L.G, q) - V(L.centre, L.G, q) - sc.uavs[i].target_offset_m[q];
      e2 += e * e;
    }
    c.formation = std::max(c.formation, std::sqrt(e2));
  }
  c.velocity = 0;
  const std::array<double, 3> vm =
      VelocityVector(V(L.centre, L.G, 3), V(L.centre, L.G, 4), t[L.centre].chi_end);
  for (int i = 0; i < L.N; ++i) {
    const std::array<double, 3> vi = VelocityVector(V(i, L.G, 3), V(i, L.G, 4), t[i].chi_end);
    c.velocity = std::max(c.velocity, std::hypot(vi[0] - vm[0], vi[1] - vm[1], vi[2] - vm[2]));
  }
  c.min_pair = kInf;
  c.min_v = kInf;
  for (int g = 0; g <= L.G; ++g)
    for (int i = 0; i < L.N; ++i) {
      for (int j = i + 1; j < L.N; ++j) {
        double d2 = 0;
        for (int q = 0; q < 3; ++q) {
          const double d = V(i, g, q) - V(j, g, q);
          d2 += d * d;
        }
        const double d = std::sqrt(d2);
        c.min_pair = std::min(c.min_pair, d);
        c.max_pair = std::max(c.max_pair, d);
      }
      c.min_v = std::min(c.min_v, V(i, g, 3));
      c.max_gamma = std::max(c.max_gamma, std::abs(V(i, g, 4)));
    }
  return c;
}

class Stage {
 public:
  Stage(const Scenario& sc, const RefineSettings& st, const Layout& L) : sc_(sc), st_(st), L_(L) {
    const ControlBounds& b = sc.bounds;
    const double lo[3] = {b.lower.thrust_n, b.lower.load_factor, b.lower.roll_rad};
    const double hi[3] = {b.upper.thrust_n, b.upper.load_factor, b.upper.roll_rad};
    nu_ = L.n - 1;
    lo_.resize(nu_);
    rg_.resize(nu_);
    for (int j = 0; j < nu_; ++j) {
      lo_[j] = lo[j % 3];
      rg_[j] = hi[j % 3] - lo[j % 3];
    }
    const ModelLimits& ml = sc.objective.limits;
    lim_ = {sc.d_safe_m + st.pair_margin_m, sc.d_comm_m - st.pair_margin_m,
            ml.v_min_mps + st.speed_margin_mps,
            std::min(st.gamma_limit_rad, ml.gamma_max_rad - 0.01)};
  }

  Eigen::VectorXd ToZ(const Eigen::VectorXd& x) const {
    Eigen::VectorXd z(nu_);
    for (int j = 0; j < nu_; ++j) z[j] = std::clamp((x[j] - lo_[j]) / rg_[j], 0.0, 1.0);
    return z;
  }
  Eigen::VectorXd ToX(const Eigen::VectorXd& z, double dt) const {
    Eigen::VectorXd x(L_.n);
    for (int j = 0; j < nu_; ++j) x[j] = lo_[j] + rg_[j] * z[j];
    ClipControls(x);
    x[L_.dt_col()] = dt;
    return x;
  }
  // Every control exactly inside its bounds.
  void ClipControls(Eigen::VectorXd& x) const {
    for (int j = 0; j < nu_; ++j) x[j] = std::clamp(x[j], lo_[j], lo_[j] + rg_[j]);
  }

  bool Converged(const System& S) const {
    const bool velocity_ok = sc_.terminal_velocity == TerminalVelocity::kFree ||
                             S.velocity_mps <= st_.repair_velocity_tol_mps;
    return S.ok && S.formation_m <= st_.repair_tol_m && velocity_ok &&
           S.pair_viol_m <= st_.hinge_slack * st_.pair_margin_m &&
           S.speed_viol_mps <= st_.hinge_slack * st_.speed_margin_mps && S.gamma_viol_rad <= 0.005;
  }

  // Projected LM at fixed dt on z in [0,1]^nu. On return z holds the last accepted point;
  // tangent (if converged) dz/dT of the minimum-norm continuation at it.
  // fail_fast: may give up early (continuation tries only; never the start or the polish).
  bool Repair(Eigen::VectorXd& z, double dt, int max_iter, Eigen::VectorXd* tangent,
              bool fail_fast = true) {
    Eigen::VectorXd x = ToX(z, dt);
    System S = Build(sc_, L_, lim_, x, true, traj_);
    if (!S.ok) return false;
    double cost = 0.5 * S.r.squaredNorm();
    double lambda = -1, nu = 2;
    std::vector<double> hist;  // cost at the start of each iteration
    for (int it = 0;; ++it) {
      if (Converged(S)) {
        if (tangent) Tangent(S, z, *tangent);
        return true;
      }
      if (it >= max_iter || lm_total_ >= st_.max_lm_total) return false;
      if (st_.stop_at && std::chrono::steady_clock::now() >= *st_.stop_at) return false;
      // Fail fast: linear (creeping) convergence is the signature of a fold ahead.
      hist.push_back(cost);
      if (fail_fast && st_.fail_fast_ratio > 0 && it >= st_.fail_fast_after &&
          cost > st_.fail_fast_ratio * hist[it - 3])
        return false;
      Eigen::MatrixXd Jz = S.J.leftCols(nu_) * rg_.asDiagonal();
      const Eigen::VectorXd g = Jz.transpose() * S.r;
      // Free variables: not held at a bound by the descent direction.
      std::vector<int> fr0;
      for (int j = 0; j < nu_; ++j) {
        if (z[j] <= 0.0 && g[j] > 0) continue;
        if (z[j] >= 1.0 && g[j] < 0) continue;
        fr0.push_back(j);
      }
      double scale = 0;
      for (int j : fr0) scale = std::max(scale, Jz.col(j).squaredNorm());
      scale = std::max(scale, 1e-300);
      if (lambda < 0) lambda = st_.lm_lambda0 * scale;
      // The normal matrix of every free set below is a principal submatrix of J^T J (when
      // the system is not underdetermined): formed once per iteration, sparsely.
      const bool primal0 = Jz.rows() >= static_cast<Eigen::Index>(fr0.size());
      const Eigen::MatrixXd Gz = primal0 ? SparseGram(Jz) : Eigen::MatrixXd();
      bool accepted = false;
      int nclip = 0;
      for (int tr = 0; tr < 12 && !accepted; ++tr) {
        // Damped minimum-norm step on the free variables; a variable the step would carry
        // past its bound is fixed there and the step re-solved for the others (so the
        // linearised residual is still met exactly when the rank permits).
        std::vector<int> fr = fr0;
        Eigen::VectorXd zn = z;
        Eigen::VectorXd rr = S.r;  // residual with the fixed variables' moves included
        nclip = 0;
        for (int pass = 0; pass < 20; ++pass) {
          const int nf = static_cast<int>(fr.size());
          Eigen::MatrixXd Jf(Jz.rows(), nf);
          for (int a = 0; a < nf; ++a) Jf.col(a) = Jz.col(fr[a]);
          const bool dual = Jf.rows() < nf;
          Eigen::MatrixXd A = dual      ? Eigen::MatrixXd(Jf * Jf.transpose())
                              : primal0 ? Eigen::MatrixXd(Gz(fr, fr))
                                        : Eigen::MatrixXd(Jf.transpose() * Jf);
          A.diagonal().array() += std::max(lambda, 1e-12 * scale);
          Eigen::VectorXd dzf;
          if (dual)
            dzf = -Jf.transpose() * A.ldlt().solve(rr);
          else
            dzf = -A.ldlt().solve(Jf.transpose() * rr);
          std::vector<int> keep;
          bool clipped = false;
          for (int a = 0; a < nf; ++a) {
            const double v = z[fr[a]] + dzf[a];
            if (v < 0.0 || v > 1.0) {
              const double b = v < 0.0 ? 0.0 : 1.0;
              rr += Jz.col(fr[a]) * (b - z[fr[a]]);
              zn[fr[a]] = b;
              clipped = true;
              ++nclip;
            } else {
              keep.push_back(fr[a]);
            }
          }
          if (!clipped || pass == 19) {
            for (int a = 0; a < nf; ++a) zn[fr[a]] = std::clamp(z[fr[a]] + dzf[a], 0.0, 1.0);
            break;
          }
          fr = keep;
        }
        const int nf = static_cast<int>(fr.size());
        const Eigen::VectorXd dz = zn - z;
        const double pred = cost - 0.5 * (S.r + Jz * dz).squaredNorm();
        Eigen::VectorXd xn = ToX(zn, dt);
        System Sn = Build(sc_, L_, lim_, xn, false, traj_);
        const double cn = Sn.ok ? 0.5 * Sn.r.squaredNorm() : kInf;
        const double rho = (pred > 0) ? (cost - cn) / pred : -1;
        if (Sn.ok && cn < cost && rho > 1e-4) {
          if (trace) {
            trace->push_back({cost, lambda, double(nf), double(nclip), double(tr), S.formation_m});
          }
          accepted = true;
          z = zn;
          cost = cn;
          lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
          nu = 2;
        } else {
          lambda *= nu;
          nu *= 2;
        }
      }
      if (!accepted) return false;
      ++lm_total_;
      x = ToX(z, dt);
      S = Build(sc_, L_, lim_, x, true, traj_);
      if (!S.ok) return false;
      cost = 0.5 * S.r.squaredNorm();
    }
  }

  // Penalty descent with dt_p free: LM (a fixed count of iterations) on
  // [r(z, dt); w (n_p dt - T_goal) / 1 s] over (z, s) with dt = dt_lo + s (dt_hi - dt_lo),
  // s in [0, 1]. Returns the last accepted (z, dt); the caller re-repairs at fixed dt.
  bool PenaltyDescend(Eigen::VectorXd& z, double& dt, double dt_lo, double dt_hi, double T_goal,
                      double w, int iters) {
    const double rgd = dt_hi - dt_lo;
    Eigen::VectorXd v(nu_ + 1);
    v.head(nu_) = z;
    v[nu_] = std::clamp((dt - dt_lo) / rgd, 0.0, 1.0);
    auto dt_of = [&](const Eigen::VectorXd& vv) { return dt_lo + rgd * vv[nu_]; };
    auto augment = [&](const System& S, const Eigen::VectorXd& vv, Eigen::VectorXd& r) {
      r.resize(S.r.size() + 1);
      r.head(S.r.size()) = S.r;
      r[S.r.size()] = w * (L_.np * dt_of(vv) - T_goal);
    };
    System S = Build(sc_, L_, lim_, ToX(v.head(nu_), dt_of(v)), true, traj_);
    if (!S.ok) return false;
    Eigen::VectorXd r;
    augment(S, v, r);
    double cost = 0.5 * r.squaredNorm(), lambda = -1, nu = 2;
    for (int it = 0; it < iters && lm_total_ < st_.max_lm_total; ++it) {
      Eigen::MatrixXd Jv = Eigen::MatrixXd::Zero(r.size(), nu_ + 1);
      Jv.topLeftCorner(S.r.size(), nu_) = S.J.leftCols(nu_) * rg_.asDiagonal();
      Jv.block(0, nu_, S.r.size(), 1) = S.J.col(L_.dt_col()) * rgd;
      Jv(S.r.size(), nu_) = w * L_.np * rgd;
      const Eigen::VectorXd g = Jv.transpose() * r;
      std::vector<int> fr;
      for (int j = 0; j <= nu_; ++j) {
        if (v[j] <= 0.0 && g[j] > 0) continue;
        if (v[j] >= 1.0 && g[j] < 0) continue;
        fr.push_back(j);
      }
      const int nf = static_cast<int>(fr.size());
      Eigen::MatrixXd Jf(Jv.rows(), nf);
      for (int a = 0; a < nf; ++a) Jf.col(a) = Jv.col(fr[a]);
      const bool dual = Jf.rows() < nf;
      const Eigen::MatrixXd G0 =
          dual ? Eigen::MatrixXd(Jf * Jf.transpose()) : Eigen::MatrixXd(Jf.transpose() * Jf);
      const double scale = std::max(1e-300, G0.diagonal().maxCoeff());
      if (lambda < 0) lambda = st_.lm_lambda0 * scale;
      bool accepted = false;
      for (int tr = 0; tr < 12 && !accepted; ++tr) {
        Eigen::MatrixXd A = G0;
        A.diagonal().array() += std::max(lambda, 1e-12 * scale);
        const Eigen::VectorXd dvf = dual ? Eigen::VectorXd(-Jf.transpose() * A.ldlt().solve(r))
                                         : Eigen::VectorXd(-A.ldlt().solve(Jf.transpose() * r));
        Eigen::VectorXd vn = v;
        for (int a = 0; a < nf; ++a) vn[fr[a]] = std::clamp(v[fr[a]] + dvf[a], 0.0, 1.0);
        const double pred = cost - 0.5 * (r + Jv * (vn - v)).squaredNorm();
        System Sn = Build(sc_, L_, lim_, ToX(vn.head(nu_), dt_of(vn)), false, traj_);
        double cn = kInf;
        Eigen::VectorXd rn;
        if (Sn.ok) {
          augment(Sn, vn, rn);
          cn = 0.5 * rn.squaredNorm();
        }
        const double rho = pred > 0 ? (cost - cn) / pred : -1;
        if (Sn.ok && cn < cost && rho > 1e-4) {
          accepted = true;
          v = vn;
          lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
          nu = 2;
        } else {
          lambda *= nu;
          nu *= 2;
        }
      }
      if (!accepted) break;
      ++lm_total_;
      S = Build(sc_, L_, lim_, ToX(v.head(nu_), dt_of(v)), true, traj_);
      if (!S.ok) return false;
      augment(S, v, r);
      cost = 0.5 * r.squaredNorm();
    }
    z = v.head(nu_);
    dt = dt_of(v);
    return true;
  }

  // Minimum-norm tangent: J_z dz + J_dt ddt = 0 with ddt = dT / n_p, per unit dT.
  void Tangent(const System& S, const Eigen::VectorXd& z, Eigen::VectorXd& tan) const {
    Eigen::MatrixXd Jz = S.J.leftCols(nu_) * rg_.asDiagonal();
    const Eigen::VectorXd jt = S.J.col(L_.dt_col()) / L_.np;
    std::vector<int> fr;
    for (int j = 0; j < nu_; ++j)
      if (z[j] > 0.0 && z[j] < 1.0) fr.push_back(j);
    const int nf = static_cast<int>(fr.size());
    Eigen::MatrixXd Jf(Jz.rows(), nf);
    for (int a = 0; a < nf; ++a) Jf.col(a) = Jz.col(fr[a]);
    Eigen::VectorXd df;
    if (Jf.rows() > nf) {
      // More residuals than free variables: the least-squares tangent (as regularised).
      Eigen::MatrixXd A = SparseGram(Jf);
      const double sc = std::max(1e-300, A.diagonal().maxCoeff());
      A.diagonal().array() += 1e-10 * sc;
      df = A.ldlt().solve(-(Jf.transpose() * jt));
    } else {
      Eigen::MatrixXd A = Jf * Jf.transpose();
      const double sc = std::max(1e-300, A.diagonal().maxCoeff());
      A.diagonal().array() += 1e-10 * sc;
      const Eigen::VectorXd y = A.ldlt().solve(-jt);
      df = Jf.transpose() * y;
    }
    tan = Eigen::VectorXd::Zero(nu_);
    for (int a = 0; a < nf; ++a) tan[fr[a]] = df[a];
  }

  int lm_total() const { return lm_total_; }
  // Diagnostics (off unless a vector is attached): per LM iteration
  // {cost, lambda, free, clipped, tries, formation_m}.
  std::vector<std::array<double, 6>>* trace = nullptr;

 private:
  const Scenario& sc_;
  const RefineSettings& st_;
  Layout L_;
  int nu_ = 0;
  Eigen::VectorXd lo_, rg_;
  Limits lim_;
  std::vector<UavTraj> traj_;
  int lm_total_ = 0;
};

}  // namespace

RefineResult Refine(const Scenario& sc, const Eigen::VectorXd& x0, const RefineSettings& st) {
  const auto t0 = std::chrono::steady_clock::now();
  RefineResult res;
  res.x = x0;
  Layout L;
  L.N = sc.num_uavs();
  L.np = sc.cptd.segments;
  L.centre = sc.centre_index;
  L.n = sc.dimension();
  L.nl = 3 * L.np + 1;
  L.threads = st.threads;
  // dt_p inside its bounds (a start outside them is repaired at the clipped value).
  const double dt0 = std::clamp(x0[L.n - 1], sc.cptd.dt_min_s, sc.cptd.dt_max_s);
  L.k = std::max(1, static_cast<int>(std::ceil(dt0 / st.h_max_s)));
  L.G = L.np * L.k;
  Layout L2 = L;
  L2.k = 2 * L.k;
  L2.G = L.np * L2.k;
  res.substeps_per_segment = L.k;
  res.T_start = L.np * x0[L.n - 1];
  res.T_end = res.T_start;
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  const ModelLimits& ml = sc.objective.limits;
  // Final acceptance: every constraint without margins on the grid and at 2x finer.
  const bool match = sc.terminal_velocity == TerminalVelocity::kMatch;
  auto passes = [&](const Check& c, double form_tol, double vel_tol) {
    return c.finite && c.formation <= form_tol && (!match || c.velocity <= vel_tol) &&
           c.min_pair >= sc.d_safe_m && c.max_pair <= sc.d_comm_m && c.min_v > ml.v_min_mps &&
           c.max_gamma < ml.gamma_max_rad;
  };
  const double vt = st.velocity_tol_mps, fvt = st.fine_velocity_tol_mps;
  auto fill = [&](const Eigen::VectorXd& x, const Check& c) {
    res.max_formation_error_m = c.formation;
    res.max_velocity_error_mps = c.velocity;
    res.min_pair_m = c.min_pair;
    res.max_pair_m = c.max_pair;
    res.min_speed_mps = c.min_v;
    res.max_abs_gamma_rad = c.max_gamma;
    res.fine_formation_error_m = FullCheck(sc, L2, x).formation;
  };
  const Check c0 = FullCheck(sc, L, x0);
  res.start_formation_error_m = c0.formation;
  const bool start_ok =
      passes(c0, st.formation_tol_m, vt) && passes(FullCheck(sc, L2, x0), st.fine_check_tol_m, fvt);
  fill(x0, c0);

  Stage stage(sc, st, L);
  auto past_deadline = [&st] {
    return st.stop_at && std::chrono::steady_clock::now() >= *st.stop_at;
  };
  Eigen::VectorXd x0c = x0;
  stage.ClipControls(x0c);
  Eigen::VectorXd z = stage.ToZ(x0c);
  Eigen::VectorXd tan;
  if (!stage.Repair(z, dt0, st.max_lm_start_repair, &tan, false)) {
    res.lm_iterations = stage.lm_total();
    res.status = "start_repair_failed;kept_start";
    res.wall_s = wall();
    return res;
  }
  // Accepted points of the continuation, T decreasing.
  std::vector<std::pair<double, Eigen::VectorXd>> path;  // (dt, z)
  path.push_back({dt0, z});
  double delta = st.delta0_s;
  std::string why = "delta_min";
  int tries = 0;
  while (true) {
    if (delta < st.delta_min_s) {
      why = "delta_min";
      break;
    }
    if (tries >= st.max_steps) {
      why = "max_steps";
      break;
    }
    if (past_deadline()) {
      why = "deadline";
      break;
    }
    if (stage.lm_total() >= st.max_lm_total) {
      why = "max_lm_total";
      break;
    }
    const double dt_cur = path.back().first;
    double dt_try = dt_cur - delta / L.np;
    if (dt_try < sc.cptd.dt_min_s) {
      dt_try = sc.cptd.dt_min_s;
      if ((dt_cur - dt_try) * L.np < st.delta_min_s) {
        why = "dt_min";
        break;
      }
    }
    ++tries;
    const double dT = (dt_cur - dt_try) * L.np;
    // Predictor: the secant of the last two accepted points, or the minimum-norm tangent
    // at the last one; after a failed secant try, the same decrease is retried once with
    // the tangent (settings.retry_with_tangent).
    auto predict = [&](bool secant) {
      Eigen::VectorXd zt = path.back().second;
      if (secant && path.size() >= 2) {
        const auto& pp = path[path.size() - 2];
        const double dTp = (pp.first - dt_cur) * L.np;
        zt += (path.back().second - pp.second) * (dT / dTp);
      } else if (tan.size() == zt.size()) {
        zt -= tan * dT;
      }
      return Eigen::VectorXd(zt.cwiseMax(0.0).cwiseMin(1.0));
    };
    const bool use_secant = st.secant_predictor && path.size() >= 2;
    Eigen::VectorXd zt = predict(use_secant);
    Eigen::VectorXd tn;
    bool ok = stage.Repair(zt, dt_try, st.max_lm_per_repair, &tn);
    if (!ok && use_secant && st.retry_with_tangent && stage.lm_total() < st.max_lm_total) {
      zt = predict(false);
      ok = stage.Repair(zt, dt_try, st.max_lm_per_repair, &tn);
    }
    if (ok) {
      path.push_back({dt_try, zt});
      tan = tn;
      ++res.continuation_steps;
      delta = std::min(delta * st.grow, st.delta_max_s);
    } else {
      delta *= st.shrink;
    }
  }
  // Endgame: dt_p free under a penalty pulling T down, then a fixed-T repair; on success
  // the continuation resumes from there (a small delta).
  for (int e = 0; e < st.endgame_rounds && stage.lm_total() < st.max_lm_total && !past_deadline();
       ++e) {
    const double dt_cur = path.back().first;
    const double dt_lo = std::max(sc.cptd.dt_min_s, dt_cur - st.endgame_span_s / L.np);
    Eigen::VectorXd ze = path.back().second;
    double dte = dt_cur;
    if (!stage.PenaltyDescend(ze, dte, dt_lo, dt_cur, L.np * dt_lo, st.endgame_weight,
                              st.endgame_iterations))
      break;
    if (dte >= dt_cur - 1e-9) break;
    Eigen::VectorXd tn;
    if (!stage.Repair(ze, dte, st.max_lm_per_repair, &tn)) break;
    path.push_back({dte, ze});
    tan = tn;
    ++res.continuation_steps;
    // Resume the continuation with small decreases.
    double d = st.delta_min_s * 4;
    for (int q = 0; q < 8 && d >= st.delta_min_s && stage.lm_total() < st.max_lm_total; ++q) {
      const double dc = path.back().first;
      const double dtt = dc - d / L.np;
      if (dtt < sc.cptd.dt_min_s) break;
      Eigen::VectorXd zt = path.back().second;
      if (tan.size() == zt.size()) zt -= tan * d;
      zt = zt.cwiseMax(0.0).cwiseMin(1.0);
      ++tries;
      if (stage.Repair(zt, dtt, st.max_lm_per_repair, &tn)) {
        path.push_back({dtt, zt});
        tan = tn;
        ++res.continuation_steps;
        d *= st.grow;
      } else {
        d *= st.shrink;
      }
    }
  }
  res.continuation_tries = tries;
  res.lm_iterations = stage.lm_total();

  // Polish: the least-T point re-repaired at the same T on a finer grid
  // (k_f = ceil(dt_p / polish_h_max_s)), so that the plan meets the formation on a much
  // finer integration too; checked on k_f and 2 k_f. Falls back to the unpolished path.
  if (st.polish_h_max_s > 0 && path.size() >= 1 && !past_deadline()) {
    const double dt = path.back().first;
    Layout Lf = L;
    Lf.k = std::max(L.k, static_cast<int>(std::ceil(dt / st.polish_h_max_s)));
    Lf.G = L.np * Lf.k;
    Layout Lf2 = Lf;
    Lf2.k = 2 * Lf.k;
    Lf2.G = L.np * Lf2.k;
    if (Lf.k > L.k) {
      Stage sf(sc, st, Lf);
      Eigen::VectorXd zf = path.back().second;
      const bool ok = sf.Repair(zf, dt, st.polish_lm_iterations, nullptr, false);
      res.lm_iterations += sf.lm_total();
      if (ok) {
        const Eigen::VectorXd x = sf.ToX(zf, dt);
        const Check c = FullCheck(sc, Lf, x);
        const Check c2 = FullCheck(sc, Lf2, x);
        const double T = L.np * dt;
        if (passes(c, st.formation_tol_m, vt) && passes(c2, st.fine_check_tol_m, fvt) &&
            (T < res.T_start || !start_ok)) {
          res.x = x;
          res.improved = true;
          res.T_end = T;
          res.substeps_per_segment = Lf.k;
          res.max_formation_error_m = c.formation;
          res.max_velocity_error_mps = c.velocity;
          res.min_pair_m = c.min_pair;
          res.max_pair_m = c.max_pair;
          res.min_speed_mps = c.min_v;
          res.max_abs_gamma_rad = c.max_gamma;
          res.fine_formation_error_m = c2.formation;
          res.status = why + ";polished;improved";
          res.wall_s = wall();
          return res;
        }
      }
    }
  }
  // The least T on the path that passes the full check (the repaired start last).
  for (int a = static_cast<int>(path.size()) - 1; a >= 0; --a) {
    const Eigen::VectorXd x = stage.ToX(path[a].second, path[a].first);
    const Check c = FullCheck(sc, L, x);
    if (!passes(c, st.formation_tol_m, vt)) continue;
    const Check c2 = FullCheck(sc, L2, x);
    if (!passes(c2, st.fine_check_tol_m, fvt)) continue;
    const double T = L.np * path[a].first;
    if (T < res.T_start || !start_ok) {
      res.x = x;
      res.improved = true;
      res.T_end = T;
      fill(x, c);
      res.status = why + ";improved";
      res.wall_s = wall();
      return res;
    }
    break;
  }
  res.status = why + ";kept_start";
  res.wall_s = wall();
  return res;
}

RefineSettings RefineSettingsFor(const Scenario& s) {
  RefineSettings r;
  r.h_max_s = s.cptd.max_step_s;
  r.polish_h_max_s = 0.5 * s.cptd.max_step_s;
  r.fine_check_tol_m = s.formation_tolerance_m;
  r.formation_tol_m = std::min(r.formation_tol_m, s.formation_tolerance_m);
  r.fine_velocity_tol_mps = s.velocity_tolerance_mps;
  r.velocity_tol_mps = std::min(r.velocity_tol_mps, s.velocity_tolerance_mps);
  r.repair_velocity_tol_mps = std::min(r.repair_velocity_tol_mps, r.velocity_tol_mps);
  // Abandon a repair that has stopped converging fast (measured in the scratch study: ~45%
  // of the LM iterations, median V5 T 78.48 s against 78.35 s without).
  r.fail_fast_ratio = 0.1;
  r.fail_fast_after = 10;
  return r;
}

// ---------------------------------------------------------------------------------------
// The constructive start (construct.hpp).
namespace {

// One UAV's controls (scaled z in [0,1]^{3 n_p}) that put it at `goal` at t = n_p dt, from
// `z` (in: the start, out: the last accepted point): projected, damped minimum-norm LM on
// the 3 terminal residuals and the speed / flight-path hinges of its own path.
struct SoloResult {
  bool converged = false;
  double error_m = kInf;
  int iterations = 0;
};

// vgoal (or null): the velocity vector it must also end with, within vtol_mps (residuals
// tau (V - vgoal) / L, as the refinement's).
SoloResult SolveSolo(const Scenario& sc, const Layout& L, int i, const std::array<double, 3>& goal,
                     const std::array<double, 3>* vgoal, double dt, const Eigen::VectorXd& lo,
                     const Eigen::VectorXd& rg, const Limits& lim, double speed_margin_mps,
                     double tol_m, double vtol_mps, int max_iter, Eigen::VectorXd& z) {
  const int nu = 3 * L.np, nl = L.nl;
  std::vector<double> local(nl);
  UavTraj t;
  auto to_local = [&](const Eigen::VectorXd& zz) {
    for (int j = 0; j < nu; ++j) local[j] = std::clamp(lo[j] + rg[j] * zz[j], lo[j], lo[j] + rg[j]);
    local[nl - 1] = dt;
  };
  // r and (with_der) J over the nu scaled controls; false when the rollout left the model.
  double viol_v = 0, viol_g = 0;  // worst hinges of the last build with derivatives
  double verr = 0;                // |V - vgoal| of the last build
  auto build = [&](const Eigen::VectorXd& zz, bool with_der, Eigen::VectorXd& r, Eigen::MatrixXd& J,
                   double& err) -> bool {
    if (with_der) viol_v = viol_g = 0;
    to_local(zz);
    if (!RolloutUav(sc, L, i, local.data(), t, with_der)) return false;
    std::vector<double> rv;
    std::vector<double> rows;
    auto V = [&](int g, int q) { return t.val[static_cast<size_t>(g) * kQ + q]; };
    auto add_row = [&](int g, int q, double w) {
      rows.resize(rows.size() + nu, 0.0);
      double* row = &rows[rows.size() - nu];
      if (!with_der) return;
      const double* d = &t.der[(static_cast<size_t>(g) * kQ + q) * nl];
      const int s = g == 0 ? -1 : L.seg_of(g);
      for (int p = 0; p <= s; ++p)
        for (int c = 0; c < 3; ++c) row[3 * p + c] = w * d[3 * p + c] * rg[3 * p + c];
    };
    double e2 = 0;
    for (int q = 0; q < 3; ++q) {
      const double e = V(L.G, q) - goal[q];
      e2 += e * e;
      rv.push_back(e / kL);
      add_row(L.G, q, 1.0 / kL);
    }
    err = std::sqrt(e2);
    verr = 0;
    if (vgoal) {
      const double w = sc.objective.velocity_weight_s / kL;
      const TerminalVel tv = TerminalVelocityOf(t, L.G);
      double ev2 = 0;
      for (int q = 0; q < 3; ++q) {
        const double e = tv.val[q] - (*vgoal)[q];
        ev2 += e * e;
        rv.push_back(w * e);
        rows.resize(rows.size() + nu, 0.0);
        if (!with_der) continue;
        double* row = &rows[rows.size() - nu];
        const double* d3 = &t.der[(static_cast<size_t>(L.G) * kQ + 3) * nl];
        const double* d4 = &t.der[(static_cast<size_t>(L.G) * kQ + 4) * nl];
        const double* d5 = t.chi_der.data();
        for (int j = 0; j < nu; ++j)
          row[j] = w * (tv.dv[q] * d3[j] + tv.dg[q] * d4[j] + tv.dc[q] * d5[j]) * rg[j];
      }
      verr = std::sqrt(ev2);
    }
    for (int g = 1; g <= L.G; ++g) {
      const double v = V(g, 3), ga = V(g, 4);
      if (v < lim.v_lo) {
        rv.push_back((lim.v_lo - v) / kVs);
        add_row(g, 3, -1.0 / kVs);
        if (with_der) viol_v = std::max(viol_v, lim.v_lo - v);
      }
      if (std::abs(ga) > lim.g_hi) {
        rv.push_back(std::abs(ga) - lim.g_hi);
        add_row(g, 4, ga > 0 ? 1.0 : -1.0);
        if (with_der) viol_g = std::max(viol_g, std::abs(ga) - lim.g_hi);
      }
    }
    r = Eigen::Map<Eigen::VectorXd>(rv.data(), static_cast<Eigen::Index>(rv.size()));
    if (with_der)
      J = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          rows.data(), static_cast<Eigen::Index>(rv.size()), nu);
    return true;
  };
  SoloResult res;
  Eigen::VectorXd r, rn;
  Eigen::MatrixXd J, Jn;
  double err = kInf;
  if (!build(z, true, r, J, err)) return res;
  double cost = 0.5 * r.squaredNorm(), lambda = -1, nu_f = 2;
  for (int it = 0;; ++it) {
    res.error_m = err;
    // Hinges within half their margins (as a refinement repair accepts them).
    const bool hinges_ok = viol_v <= 0.5 * speed_margin_mps && viol_g <= 0.005;
    if (err <= tol_m && (!vgoal || verr <= vtol_mps) && hinges_ok) {
      res.converged = true;
      return res;
    }
    if (it >= max_iter) return res;
    const Eigen::VectorXd g = J.transpose() * r;
    std::vector<int> fr;
    for (int j = 0; j < nu; ++j) {
      if (z[j] <= 0.0 && g[j] > 0) continue;
      if (z[j] >= 1.0 && g[j] < 0) continue;
      fr.push_back(j);
    }
    const int nf = static_cast<int>(fr.size());
    if (nf == 0) return res;
    Eigen::MatrixXd Jf(J.rows(), nf);
    for (int a = 0; a < nf; ++a) Jf.col(a) = J.col(fr[a]);
    const Eigen::MatrixXd G0 = Jf * Jf.transpose();
    const double scale = std::max(1e-300, G0.diagonal().maxCoeff());
    if (lambda < 0) lambda = 1e-6 * scale;
    bool accepted = false;
    for (int tr = 0; tr < 12 && !accepted; ++tr) {
      Eigen::MatrixXd A = G0;
      A.diagonal().array() += std::max(lambda, 1e-12 * scale);
      const Eigen::VectorXd df = -Jf.transpose() * A.ldlt().solve(r);
      Eigen::VectorXd zn = z;
      for (int a = 0; a < nf; ++a) zn[fr[a]] = std::clamp(z[fr[a]] + df[a], 0.0, 1.0);
      const double pred = cost - 0.5 * (r + J * (zn - z)).squaredNorm();
      double en = kInf;
      const bool ok = build(zn, false, rn, Jn, en);
      const double cn = ok ? 0.5 * rn.squaredNorm() : kInf;
      const double rho = pred > 0 ? (cost - cn) / pred : -1;
      if (ok && cn < cost && rho > 1e-4) {
        accepted = true;
        z = zn;
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
        nu_f = 2;
      } else {
        lambda *= nu_f;
        nu_f *= 2;
      }
    }
    if (!accepted) return res;
    ++res.iterations;
    if (!build(z, true, r, J, err)) return res;
    cost = 0.5 * r.squaredNorm();
  }
}

}  // namespace

ConstructResult Construct(const Scenario& sc, const ConstructSettings& cs) {
  const auto t0 = std::chrono::steady_clock::now();
  ConstructResult res;
  Layout L;
  L.N = sc.num_uavs();
  L.np = sc.cptd.segments;
  L.centre = sc.centre_index;
  L.n = sc.dimension();
  L.nl = 3 * L.np + 1;
  const int nu = 3 * L.np;
  const ControlBounds& b = sc.bounds;
  const double blo[3] = {b.lower.thrust_n, b.lower.load_factor, b.lower.roll_rad};
  const double bhi[3] = {b.upper.thrust_n, b.upper.load_factor, b.upper.roll_rad};
  Eigen::VectorXd lo(nu), rg(nu);
  for (int j = 0; j < nu; ++j) {
    lo[j] = blo[j % 3];
    rg[j] = bhi[j % 3] - blo[j % 3];
  }
  const ModelLimits& ml = sc.objective.limits;
  const Limits lim{0, kInf, ml.v_min_mps + cs.speed_margin_mps,
                   std::min(cs.gamma_limit_rad, ml.gamma_max_rad - 0.01)};
  // Trim of UAV i: steady flight at its initial speed and flight-path angle, wings level.
  auto trim = [&](int i) {
    const UavState& s = sc.uavs[i].initial;
    const Airframe& a = sc.airframe;
    const double u[3] = {a.drag_factor() * s.v * s.v + a.weight_n * std::sin(s.gamma),
                         std::cos(s.gamma), 0.0};
    Eigen::VectorXd z(nu);
    for (int j = 0; j < nu; ++j) z[j] = std::clamp((u[j % 3] - lo[j]) / rg[j], 0.0, 1.0);
    return z;
  };
  // All UAVs at one dt: the centre flies its trim; every other UAV is solved alone for
  // its place relative to the centre's end point (the UAVs are independent given the
  // centre, so they are solved on up to cs.threads threads, bit-identically).
  std::vector<Eigen::VectorXd> zs(L.N);
  // With matched terminal velocities, every UAV also ends with one velocity vector: the
  // UAVs' mean initial heading (the centre's if they cancel), at their mean initial speed.
  const bool match = sc.terminal_velocity == TerminalVelocity::kMatch;
  std::array<double, 3> vgoal{0, 0, 0};
  if (match) {
    double speed = 0;
    std::array<double, 3> dir{0, 0, 0};
    for (int i = 0; i < L.N; ++i) {
      const std::array<double, 3> vi = VelocityVector(sc.uavs[i].initial);
      speed += sc.uavs[i].initial.v / L.N;
      for (int q = 0; q < 3; ++q) dir[q] += vi[q] / sc.uavs[i].initial.v;
    }
    double norm = std::hypot(dir[0], dir[1], dir[2]);
    if (norm < 1e-6 * L.N) {
      dir = VelocityVector(sc.uavs[L.centre].initial);
      norm = std::hypot(dir[0], dir[1], dir[2]);
    }
    for (int q = 0; q < 3; ++q) vgoal[q] = speed * dir[q] / norm;
    res.velocity_goal_mps = vgoal;
  }
  // The seed's perturbation of the formation's placement, drawn once (per axis, a fraction
  // of the rms displacement at each dt_p).
  std::array<double, 3> dc{0, 0, 0};
  if (cs.seed != 0) {
    Rng rng(cs.seed);
    for (int q = 0; q < 3; ++q) dc[q] = rng.Uniform(-1, 1) * cs.placement_jitter;
  }
  // abort_early: stop at the first UAV that fails (which others were solved then depends on
  // the threads' timing, so only a try whose plan is not kept may abort).
  auto solve_all = [&](double dt, bool abort_early) -> int {
    L.k = std::max(1, static_cast<int>(std::ceil(dt / cs.h_max_s)));
    L.G = L.np * L.k;
    // Every UAV's trim end point e_i; the formation is placed where it needs the least
    // squared displacement overall: its centre at c = mean_i (e_i - r_i).
    std::vector<std::array<double, 3>> ends(L.N);
    std::array<double, 3> c{0, 0, 0};
    for (int i = 0; i < L.N; ++i) {
      zs[i] = trim(i);
      std::vector<double> li(L.nl);
      for (int j = 0; j < nu; ++j) li[j] = lo[j] + rg[j] * zs[i][j];
      li[L.nl - 1] = dt;
      UavTraj ti;
      if (!RolloutUav(sc, L, i, li.data(), ti, false)) return 0;
      for (int q = 0; q < 3; ++q) {
        ends[i][q] = ti.val[static_cast<size_t>(L.G) * kQ + q];
        c[q] += (ends[i][q] - sc.uavs[i].target_offset_m[q]) / L.N;
      }
    }
    double ms = 0;  // mean squared displacement to the places
    for (int i = 0; i < L.N; ++i)
      for (int q = 0; q < 3; ++q) {
        const double d = c[q] + sc.uavs[i].target_offset_m[q] - ends[i][q];
        ms += d * d / L.N;
      }
    for (int q = 0; q < 3; ++q) c[q] += dc[q] * std::sqrt(ms);
    std::vector<char> ok(L.N, 0);
    std::vector<int> iters(L.N, 0);
    std::atomic<bool> failed{false};  // one UAV failed: the others need not be solved
    auto work = [&](int i) {
      if (failed.load()) return;
      const auto& off = sc.uavs[i].target_offset_m;
      const std::array<double, 3> goal{c[0] + off[0], c[1] + off[1], c[2] + off[2]};
      const std::array<double, 3>& p0 = ends[i];
      const std::array<double, 3> v0 = VelocityVector(sc.uavs[i].initial);  // the trim's
      // Homotopy on the goal: from the trim's own end point (and velocity) to the place, in
      // equal steps (a long horizon makes the end point very nonlinear in the controls).
      SoloResult s;
      for (int h = 1; h <= cs.homotopy_steps; ++h) {
        const double f = static_cast<double>(h) / cs.homotopy_steps;
        const std::array<double, 3> gh{p0[0] + f * (goal[0] - p0[0]), p0[1] + f * (goal[1] - p0[1]),
                                       p0[2] + f * (goal[2] - p0[2])};
        const std::array<double, 3> vh{v0[0] + f * (vgoal[0] - v0[0]),
                                       v0[1] + f * (vgoal[1] - v0[1]),
                                       v0[2] + f * (vgoal[2] - v0[2])};
        const bool last = h == cs.homotopy_steps;
        s = SolveSolo(sc, L, i, gh, match ? &vh : nullptr, dt, lo, rg, lim, cs.speed_margin_mps,
                      last ? cs.tol_m : cs.stage_tol_m,
                      last ? cs.velocity_tol_mps : cs.stage_velocity_tol_mps, cs.max_iterations,
                      zs[i]);
        iters[i] += s.iterations;
        if (!s.converged) break;
      }
      ok[i] = s.converged;
      if (!s.converged && abort_early) failed = true;
    };
    const int nt = std::max(1, std::min(cs.threads, L.N));
    std::vector<std::thread> pool;
    for (int t = 0; t < nt; ++t)
      pool.emplace_back([&, t] {
        for (int i = t; i < L.N; i += nt) work(i);
      });
    for (auto& th : pool) th.join();
    int n_ok = 0;
    for (int i = 0; i < L.N; ++i) {
      n_ok += ok[i];
      if (!abort_early) res.lm_iterations += iters[i];
    }
    return n_ok;
  };
  // The least dt (to a factor) at which every UAV reaches its place: up from dt_start by
  // `grow` to the first success, then bisection between it and the last failure.
  double dt_ok = -1, dt_bad = -1;
  for (double dt = std::max(sc.cptd.dt_min_s, cs.dt_start_s);; dt *= cs.grow) {
    dt = std::min(dt, sc.cptd.dt_max_s);
    ++res.tries;
    if (solve_all(dt, true) == L.N) {
      dt_ok = dt;
      break;
    }
    dt_bad = dt;
    if (dt >= sc.cptd.dt_max_s) break;
  }
  if (dt_ok < 0) {
    // Every UAV on its trim at the largest dt_p: a plan to hand on, never a feasible one.
    res.x = Eigen::VectorXd(L.n);
    for (int i = 0; i < L.N; ++i) res.x.segment(i * nu, nu) = lo + rg.cwiseProduct(trim(i));
    res.x[L.n - 1] = sc.cptd.dt_max_s;
    res.status = "no_dt";
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }
  if (dt_bad > 0) {
    for (int s = 0; s < cs.bisections; ++s) {
      const double mid = std::sqrt(dt_ok * dt_bad);
      ++res.tries;
      if (solve_all(mid, true) == L.N)
        dt_ok = mid;
      else
        dt_bad = mid;
    }
  }
  res.dt_min_s = dt_ok;
  const double dt = std::min(sc.cptd.dt_max_s, dt_ok * cs.dt_factor);
  ++res.tries;
  res.found = solve_all(dt, false) == L.N;
  res.x = Eigen::VectorXd(L.n);
  for (int i = 0; i < L.N; ++i)
    for (int j = 0; j < nu; ++j) res.x[i * nu + j] = lo[j] + rg[j] * zs[i][j];
  res.x[L.n - 1] = dt;
  res.status = res.found ? "found" : "failed_at_margin";
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace apiary
