// The optimisers behind MakeOptimizer (private to the core library).
#pragma once

#include <memory>
#include <vector>

#include "apiary/optimizer.hpp"

namespace apiary::detail {

// Basic and modified artificial bee colony (Karaboga 2005; Yang et al. 2023, Eqs. 23-28).
class Abc final : public Optimizer {
 public:
  Abc(const Problem& problem, const AbcSettings& s, std::uint64_t seed);
  std::string name() const override { return s_.modified ? "mabc" : "abc"; }
  const CandidateBatch& Ask() override;
  void Tell(const std::vector<Objective>& results) override;

  // Eq. 24 generalised to [mr_min, mr_max]; exposed for tests.
  static double ModificationRate(double J, double J_min, double J_max, double mr_min,
                                 double mr_max);
  // The k best distinct food sources (real coordinates), best first.
  std::vector<Eigen::VectorXd> BestSources(int k) const;

 private:
  enum class Phase { kInit, kEmployed, kOnlooker, kScout };
  void EmployedCandidate(int i, Eigen::Ref<Eigen::VectorXd> out);
  void OnlookerCandidate(int i, Eigen::Ref<Eigen::VectorXd> out);
  void Greedy(int column, const Objective& o);
  void PrepareOnlookers();
  int PickByFitness();

  AbcSettings s_;
  double mr_min_, mr_max_;
  Eigen::MatrixXd foods_;  // dim x N_f
  std::vector<Objective> obj_;
  std::vector<int> trial_;
  Phase phase_ = Phase::kInit;
  int next_ = 0;  // position within the current phase
  int scout_ = -1;
  CandidateBatch batch_;
  std::vector<int> target_;  // source index of each column of batch_
  std::vector<double> cumulative_fitness_;
};

class Pso : public Optimizer {
 public:
  Pso(const Problem& problem, const PsoSettings& s, std::uint64_t seed);
  std::string name() const override { return "pso"; }
  const CandidateBatch& Ask() override;
  void Tell(const std::vector<Objective>& results) override;

 protected:
  // Called after each velocity/position update, before the next Ask.
  virtual void AfterMove() {}

  PsoSettings s_;
  Eigen::MatrixXd x_, v_, pbest_;  // dim x particles
  std::vector<Objective> pbest_obj_;
  Eigen::VectorXd vmax_;
  int gbest_ = 0;
  bool initialised_ = false;
};

// Michalewicz's non-uniform mutation of gene j at generation t of horizon T_h.
double NonUniformMutation(Rng& rng, double x, double lo, double hi, int t, int horizon, double rho);

class Ga final : public Optimizer {
 public:
  Ga(const Problem& problem, const GaSettings& s, std::uint64_t seed);
  std::string name() const override { return "ga"; }
  const CandidateBatch& Ask() override;
  void Tell(const std::vector<Objective>& results) override;

 private:
  int Tournament();
  void BuildOffspring();

  GaSettings s_;
  Eigen::MatrixXd pop_;
  std::vector<Objective> obj_;
  CandidateBatch batch_;
  bool initialised_ = false;
};

class Hpsoga final : public Pso {
 public:
  Hpsoga(const Problem& problem, const HpsogaSettings& s, std::uint64_t seed);
  std::string name() const override { return "hpsoga"; }

 private:
  void AfterMove() override;
  HpsogaSettings h_;
  std::vector<int> pool_;
};

}  // namespace apiary::detail

namespace apiary::detail {

// CMA-ES with IPOP restarts (CmaesSettings). Works in the box normalised to [0, 1]^D; a
// sample is reflected into the box and the reflected point is used for the update.
class Cmaes final : public Optimizer {
 public:
  Cmaes(const Problem& problem, const CmaesSettings& s, std::uint64_t seed);
  std::string name() const override { return "cmaes"; }
  const CandidateBatch& Ask() override;
  void Tell(const std::vector<Objective>& results) override;
  // Means for the first runs (real coordinates): run k starts from point k, with `sigma0`;
  // later runs start from InitialPoint with the settings' sigma0.
  void SetStartPoints(std::vector<Eigen::VectorXd> points, double sigma0);
  int restarts() const { return restarts_; }

 private:
  void StartRun();
  void UpdateEigen();

  CmaesSettings s_;
  int lambda_ = 0, mu_ = 0, restarts_ = 0;
  bool running_ = false;
  Eigen::VectorXd weights_;
  double mueff_ = 0, cs_ = 0, ds_ = 0, cc_ = 0, c1_ = 0, cmu_ = 0, chin_ = 0, sigma_ = 0;
  Eigen::VectorXd mean_, ps_, pc_, eig_d_;
  Eigen::MatrixXd C_, B_, U_;  // U_: normalised samples (dim x lambda)
  CandidateBatch X_;
  int gen_ = 0, eigen_gen_ = 0;
  std::vector<double> best_history_;
  std::vector<Eigen::VectorXd> starts_;
  double start_sigma_ = 0;
};

// The modified ABC, then CMA-ES from its best sources (HybridSettings).
class Hybrid final : public Optimizer {
 public:
  Hybrid(const Problem& problem, const OptimizerSettings& s, std::uint64_t seed);
  std::string name() const override { return "hybrid"; }
  const CandidateBatch& Ask() override;
  void Tell(const std::vector<Objective>& results) override;

 private:
  HybridSettings h_;
  std::unique_ptr<Abc> abc_;
  std::unique_ptr<Cmaes> cma_;
  int abc_cycles_ = 0;
};

}  // namespace apiary::detail
