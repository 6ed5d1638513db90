// The batch kernels against the scalar reference rollout.
#include <gtest/gtest.h>

#include <cmath>

#include "apiary/app/bench_support.hpp"
#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"
#include "apiary/rng.hpp"

namespace apiary {
namespace {

Scenario Load(const std::string& name) {
  return LoadScenarioFile(std::string(APIARY_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
}

std::vector<Kernel> BatchKernels() {
  std::vector<Kernel> ks;
  for (Kernel k : {Kernel::kSse2, Kernel::kAvx2, Kernel::kAvx512}) {
    if (KernelSupported(k)) ks.push_back(k);
  }
  return ks;
}

bool Close(double a, double b, double rel = 1e-6, double abs = 1e-9) {
  return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + abs;
}

// Uniform candidates (most leave the model: the penalty path) and near-trim ones (which
// stay in: the full rollout).
CandidateBatch Mixed(const FormationProblem& p, int uniform, int trim, std::uint64_t seed) {
  CandidateBatch X(p.dimension(), uniform + trim);
  Rng rng(seed);
  for (int c = 0; c < uniform; ++c) {
    for (int j = 0; j < p.dimension(); ++j) X(j, c) = rng.Uniform(p.lower()[j], p.upper()[j]);
  }
  X.rightCols(trim) = app::NearTrim(p, trim, seed + 1);
  return X;
}

struct Stats {
  int n = 0, left_model = 0, verdict_flips = 0, near_threshold = 0;
};

Stats Compare(const Scenario& sc, Kernel k, const CandidateBatch& X) {
  const FormationProblem ref(sc, Kernel::kScalar), fast(sc, k);
  std::vector<Objective> a(X.cols()), b(X.cols());
  ref.EvaluateRange(X, 0, static_cast<int>(X.cols()), a.data());
  fast.EvaluateRange(X, 0, static_cast<int>(X.cols()), b.data());
  Stats s;
  for (int c = 0; c < X.cols(); ++c) {
    const Objective &r = a[c], &f = b[c];
    ++s.n;
    s.left_model += r.in_model ? 0 : 1;
    EXPECT_EQ(r.in_model, f.in_model) << KernelName(k) << " candidate " << c;
    if (r.in_model != f.in_model) continue;
    EXPECT_TRUE(Close(r.T, f.T, 1e-12)) << c;
    EXPECT_TRUE(Close(r.time_in_model_s, f.time_in_model_s, 1e-12)) << c;
    EXPECT_TRUE(Close(r.J, f.J)) << KernelName(k) << " candidate " << c << ": " << r.J << " vs "
                                 << f.J;
    EXPECT_TRUE(Close(r.J1, f.J1)) << c << ": " << r.J1 << " vs " << f.J1;
    EXPECT_TRUE(Close(r.J2, f.J2)) << c << ": " << r.J2 << " vs " << f.J2;
    EXPECT_TRUE(Close(r.J3, f.J3)) << c << ": " << r.J3 << " vs " << f.J3;
    EXPECT_TRUE(Close(r.formation_error_m, f.formation_error_m, 1e-6, 1e-6)) << c;
    if (r.feasible() != f.feasible()) {
      // Only where a pair distance lies within rounding of d_safe or d_comm: then the
      // breach integral on the other side is of rounding size.
      ++s.verdict_flips;
      EXPECT_LT(std::max({r.J1, r.J2, f.J1, f.J2}), 1e-6) << c;
      ++s.near_threshold;
    }
  }
  return s;
}

TEST(BatchKernel, AgreesWithTheScalarReferenceOnThousandsOfCandidates) {
  ASSERT_FALSE(BatchKernels().empty());
  for (const char* name : {"paper_v5", "triangle7", "paper_v5_dsafe5m"}) {
    const Scenario sc = Load(name);
    const FormationProblem p(sc, Kernel::kScalar);
    const CandidateBatch X = Mixed(p, 3000, 1000, 17);
    for (Kernel k : BatchKernels()) {
      const Stats s = Compare(sc, k, X);
      EXPECT_GT(s.left_model, 1000) << name;  // the penalty path was exercised
      EXPECT_LT(s.left_model, 4000) << name;  // and the full rollout too
      RecordProperty(std::string(name) + "_" + KernelName(k) + "_verdict_flips", s.verdict_flips);
    }
  }
}

TEST(BatchKernel, GradedPenaltyAgreesToo) {
  Scenario sc = Load("paper_v5");
  sc.objective.nonphysical_mode = NonphysicalMode::kGraded;
  const FormationProblem p(sc, Kernel::kScalar);
  const CandidateBatch X = Mixed(p, 2000, 200, 5);
  for (Kernel k : BatchKernels()) Compare(sc, k, X);
}

TEST(BatchKernel, PartialGroupsAndSingleCandidatesMatchTheBatch) {
  const Scenario sc = Load("paper_v5");
  for (Kernel k : BatchKernels()) {
    const FormationProblem p(sc, k);
    const CandidateBatch X = Mixed(p, 7, 6, 3);  // 13: not a multiple of any width
    std::vector<Objective> all(13), part(5);
    p.EvaluateRange(X, 0, 13, all.data());
    p.EvaluateRange(X, 3, 8, part.data());
    for (int c = 0; c < 13; ++c) {
      EXPECT_EQ(p.Evaluate(X.col(c).data()).J, all[c].J) << KernelName(k) << " " << c;
    }
    for (int c = 0; c < 5; ++c) EXPECT_EQ(part[c].J, all[c + 3].J);
  }
}

TEST(BatchKernel, OptimiserRunsMatchTheScalarReference) {
  const Scenario sc = Load("paper_v5");
  OptimizerSettings s;
  s.abc.food_sources = 40;
  s.abc.onlookers = 80;
  for (Kernel k : BatchKernels()) {
    const FormationProblem ref(sc, Kernel::kScalar), fast(sc, k);
    SerialEvaluator ev;
    auto o1 = MakeOptimizer("mabc", s, ref, 9);
    auto o2 = MakeOptimizer("mabc", s, fast, 9);
    const RunResult a = Minimize(*o1, ref, ev, Budget::Cycles(40), 9);
    const RunResult b = Minimize(*o2, fast, ev, Budget::Cycles(40), 9);
    // Greedy selections compare costs; a rounding-size difference can flip one only when
    // two costs tie to ~1e-15, so the runs follow the same path here.
    EXPECT_EQ(a.best_x, b.best_x) << KernelName(k);
    EXPECT_TRUE(Close(a.best.J, b.best.J, 1e-12)) << a.best.J << " vs " << b.best.J;
  }
}

TEST(BatchKernel, NamesAndSupport) {
  EXPECT_EQ(ParseKernel("scalar"), Kernel::kScalar);
  EXPECT_EQ(ParseKernel("avx2"), Kernel::kAvx2);
  EXPECT_TRUE(KernelSupported(ParseKernel("auto")));
  EXPECT_TRUE(KernelSupported(Kernel::kSse2));
  try {
    ParseKernel("neon");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "kernel = 'neon': must be auto, scalar, sse2, avx2 or avx512");
  }
}

}  // namespace
}  // namespace apiary
