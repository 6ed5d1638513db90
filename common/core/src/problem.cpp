#include "apiary/problem.hpp"

namespace apiary {

void Problem::EvaluateRange(const CandidateBatch& X, int begin, int end, Objective* out) const {
  for (int c = begin; c < end; ++c) out[c - begin] = Evaluate(X.col(c).data());
}

bool Problem::SampleNearTrim(Rng&, double, Eigen::Ref<Eigen::VectorXd>) const { return false; }

}  // namespace apiary
