// CMA-ES (Hansen 2016, "The CMA Evolution Strategy: A Tutorial", default parameters) with
// IPOP restarts (Auger & Hansen 2005), written with Eigen. The search runs in the box
// normalised to [0, 1]^D, so that one step size fits variables of very different ranges
// (thrust in N, roll in rad, dt_p in s).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "algorithms.hpp"

namespace apiary::detail {
namespace {

// Reflects u into [0, 1] (a triangle wave, so any real maps into the box).
double Reflect(double u) {
  if (!std::isfinite(u)) return 0.5;
  double r = std::fmod(std::abs(u), 2.0);
  return r > 1.0 ? 2.0 - r : r;
}

}  // namespace

Cmaes::Cmaes(const Problem& problem, const CmaesSettings& s, std::uint64_t seed)
    : Optimizer(problem, seed), s_(s) {
  lambda_ =
      s_.population > 0 ? s_.population : 4 + static_cast<int>(std::floor(3 * std::log(dim_)));
  start_sigma_ = s_.sigma0;
}

void Cmaes::SetStartPoints(std::vector<Eigen::VectorXd> points, double sigma0) {
  starts_ = std::move(points);
  start_sigma_ = sigma0;
}

void Cmaes::StartRun() {
  const int n = dim_;
  mu_ = lambda_ / 2;
  weights_.resize(mu_);
  for (int i = 0; i < mu_; ++i) weights_[i] = std::log(mu_ + 0.5) - std::log(i + 1.0);
  weights_ /= weights_.sum();
  mueff_ = 1.0 / weights_.squaredNorm();
  cs_ = (mueff_ + 2) / (n + mueff_ + 5);
  ds_ = 1 + 2 * std::max(0.0, std::sqrt((mueff_ - 1) / (n + 1)) - 1) + cs_;
  cc_ = (4 + mueff_ / n) / (n + 4 + 2 * mueff_ / n);
  c1_ = 2 / ((n + 1.3) * (n + 1.3) + mueff_);
  cmu_ = std::min(1 - c1_, 2 * (mueff_ - 2 + 1 / mueff_) / ((n + 2) * (n + 2) + mueff_));
  chin_ = std::sqrt(static_cast<double>(n)) * (1 - 1.0 / (4 * n) + 1.0 / (21.0 * n * n));
  Eigen::VectorXd x(n);
  const int run = restarts_;
  if (run < static_cast<int>(starts_.size())) {
    x = starts_[run];
    sigma_ = start_sigma_;
  } else {
    InitialPoint(0, 1, x);  // near trim if configured (trim_fraction > 0), else uniform
    sigma_ = s_.sigma0;
  }
  mean_ = ((x - lo_).array() / (hi_ - lo_).array()).matrix();
  ps_ = Eigen::VectorXd::Zero(n);
  pc_ = Eigen::VectorXd::Zero(n);
  C_ = Eigen::MatrixXd::Identity(n, n);
  B_ = Eigen::MatrixXd::Identity(n, n);
  eig_d_ = Eigen::VectorXd::Ones(n);
  U_.resize(n, lambda_);
  X_.resize(n, lambda_);
  gen_ = 0;
  eigen_gen_ = 0;
  best_history_.clear();
  running_ = true;
}

void Cmaes::UpdateEigen() {
  C_ = C_.triangularView<Eigen::Upper>();  // enforce symmetry from the upper triangle
  C_ = C_.selfadjointView<Eigen::Upper>();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C_);
  B_ = es.eigenvectors();
  eig_d_ = es.eigenvalues().cwiseMax(1e-300).cwiseSqrt();
  eigen_gen_ = gen_;
}

const CandidateBatch& Cmaes::Ask() {
  if (!running_) StartRun();
  Eigen::VectorXd z(dim_);
  for (int k = 0; k < lambda_; ++k) {
    for (int j = 0; j < dim_; ++j) z[j] = rng_.Normal();
    const Eigen::VectorXd u = mean_ + sigma_ * (B_ * eig_d_.cwiseProduct(z));
    for (int j = 0; j < dim_; ++j) {
      U_(j, k) = Reflect(u[j]);
      X_(j, k) = lo_[j] + U_(j, k) * (hi_[j] - lo_[j]);
    }
    Clip(X_.col(k));
  }
  return X_;
}

void Cmaes::Tell(const std::vector<Objective>& results) {
  CheckTell(results, X_);
  CountEvaluations(static_cast<long long>(results.size()));
  for (int k = 0; k < lambda_; ++k) Consider(X_.col(k), results[k]);
  std::vector<int> order(lambda_);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return results[a].J < results[b].J; });

  const Eigen::VectorXd old = mean_;
  mean_.setZero();
  for (int i = 0; i < mu_; ++i) mean_ += weights_[i] * U_.col(order[i]);
  const Eigen::VectorXd yw = (mean_ - old) / sigma_;
  const Eigen::VectorXd inv_sqrt_c_yw = B_ * (B_.transpose() * yw).cwiseQuotient(eig_d_);
  ps_ = (1 - cs_) * ps_ + std::sqrt(cs_ * (2 - cs_) * mueff_) * inv_sqrt_c_yw;
  ++gen_;
  const double ps_norm = ps_.norm();
  const bool hsig =
      ps_norm / std::sqrt(1 - std::pow(1 - cs_, 2.0 * gen_)) < (1.4 + 2.0 / (dim_ + 1)) * chin_;
  pc_ = (1 - cc_) * pc_ + (hsig ? std::sqrt(cc_ * (2 - cc_) * mueff_) : 0.0) * yw;
  Eigen::MatrixXd Y(dim_, mu_);
  for (int i = 0; i < mu_; ++i) Y.col(i) = (U_.col(order[i]) - old) / sigma_;
  C_ = (1 - c1_ - cmu_) * C_ + c1_ * (pc_ * pc_.transpose() + (hsig ? 0.0 : cc_ * (2 - cc_)) * C_) +
       cmu_ * Y * weights_.asDiagonal() * Y.transpose();
  sigma_ *= std::exp((cs_ / ds_) * (ps_norm / chin_ - 1));
  sigma_ = std::min(sigma_, 1.0);  // the box is [0, 1]: a larger step only reflects
  if (gen_ - eigen_gen_ > lambda_ / (c1_ + cmu_) / dim_ / 10) UpdateEigen();
  ++cycles_;

  // Stagnation: restart with a doubled population (IPOP).
  best_history_.push_back(results[order[0]].J);
  const int window = 10 + static_cast<int>(std::ceil(30.0 * dim_ / lambda_));
  bool stop = sigma_ * eig_d_.maxCoeff() < s_.tol_x ||
              eig_d_.maxCoeff() > 1e7 * eig_d_.minCoeff();  // condition number > 1e14
  if (static_cast<int>(best_history_.size()) >= window) {
    const auto first = best_history_.end() - window;
    const double hi = *std::max_element(first, best_history_.end());
    const double lo = *std::min_element(first, best_history_.end());
    stop = stop || hi - lo <= s_.tol_fun * std::max(std::abs(lo), 1e-300);
  }
  if (stop && s_.restarts && restarts_ < s_.max_restarts) {
    ++restarts_;
    lambda_ *= 2;
    running_ = false;
  }
}

Hybrid::Hybrid(const Problem& problem, const OptimizerSettings& s, std::uint64_t seed)
    : Optimizer(problem, seed), h_(s.hybrid) {
  AbcSettings a = s.abc;
  a.modified = true;
  abc_ = std::make_unique<Abc>(problem, a, seed);
  abc_->set_init(s.init);
  cma_ = std::make_unique<Cmaes>(problem, s.cmaes, seed ^ 0x9e3779b97f4a7c15ULL);
  cma_->set_init(s.init);
}

const CandidateBatch& Hybrid::Ask() { return abc_ ? abc_->Ask() : cma_->Ask(); }

void Hybrid::Tell(const std::vector<Objective>& results) {
  Optimizer& inner = abc_ ? static_cast<Optimizer&>(*abc_) : static_cast<Optimizer&>(*cma_);
  inner.Tell(results);
  CountEvaluations(static_cast<long long>(results.size()));
  if (inner.has_best()) Consider(inner.best_x(), inner.best());
  if (abc_) {
    abc_cycles_ = abc_->cycles();
    cycles_ = abc_cycles_;
    if (abc_->evaluations() >= h_.abc_evaluations) {
      // Refine the best sources: restart k of CMA-ES starts from the k-th best.
      cma_->SetStartPoints(abc_->BestSources(h_.sources), h_.sigma0);
      abc_.reset();
    }
  } else {
    cycles_ = abc_cycles_ + cma_->cycles();
  }
}

}  // namespace apiary::detail
