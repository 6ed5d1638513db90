// Classic test functions behind the Problem interface (minimisation).
#pragma once

#include <memory>
#include <string>

#include "apiary/problem.hpp"

namespace apiary {

enum class TestFunction {
  kSphere,      // sum x^2, [-100, 100]^D, optimum 0
  kRosenbrock,  // sum 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2, [-30, 30]^D, optimum 0
  kAckley,      // Yao et al. 1999 f10, [-32, 32]^D, optimum 0
  kSchwefel,    // Generalized Schwefel 2.26, -sum x sin(sqrt|x|), [-500, 500]^D,
                // optimum -418.9829 D (-12569.5 for D = 30)
};

// "sphere", "rosenbrock", "ackley", "schwefel"; throws std::invalid_argument otherwise.
TestFunction ParseTestFunction(const std::string& name);

class TestFunctionProblem final : public Problem {
 public:
  TestFunctionProblem(TestFunction f, int dimension);
  std::string name() const override;
  int dimension() const override { return static_cast<int>(lower_.size()); }
  const Eigen::VectorXd& lower() const override { return lower_; }
  const Eigen::VectorXd& upper() const override { return upper_; }
  Objective Evaluate(const double* x) const override;
  // The known global minimum value.
  double optimum() const;

 private:
  TestFunction f_;
  Eigen::VectorXd lower_, upper_;
};

}  // namespace apiary
