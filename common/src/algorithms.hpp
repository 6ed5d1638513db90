// The optimisers behind MakeOptimizer (private to the core library).
#pragma once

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
