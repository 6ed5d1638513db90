#include "apiary/benchmark_functions.hpp"

#include <cmath>
#include <stdexcept>

namespace apiary {

TestFunction ParseTestFunction(const std::string& name) {
  if (name == "sphere") return TestFunction::kSphere;
  if (name == "rosenbrock") return TestFunction::kRosenbrock;
  if (name == "ackley") return TestFunction::kAckley;
  if (name == "schwefel") return TestFunction::kSchwefel;
  throw std::invalid_argument("function = '" + name +
                              "': must be one of sphere, rosenbrock, ackley, schwefel");
}

TestFunctionProblem::TestFunctionProblem(TestFunction f, int dimension) : f_(f) {
  if (dimension < 1 || (f == TestFunction::kRosenbrock && dimension < 2)) {
    throw std::invalid_argument("dimension = " + std::to_string(dimension) +
                                ": must be >= 1 (>= 2 for rosenbrock)");
  }
  double b = 100;
  switch (f) {
    case TestFunction::kSphere:
      b = 100;
      break;
    case TestFunction::kRosenbrock:
      b = 30;
      break;
    case TestFunction::kAckley:
      b = 32;
      break;
    case TestFunction::kSchwefel:
      b = 500;
      break;
  }
  lower_ = Eigen::VectorXd::Constant(dimension, -b);
  upper_ = Eigen::VectorXd::Constant(dimension, b);
}

std::string TestFunctionProblem::name() const {
  switch (f_) {
    case TestFunction::kSphere:
      return "sphere";
    case TestFunction::kRosenbrock:
      return "rosenbrock";
    case TestFunction::kAckley:
      return "ackley";
    case TestFunction::kSchwefel:
      return "schwefel";
  }
  return "?";
}

double TestFunctionProblem::optimum() const {
  return f_ == TestFunction::kSchwefel ? -418.9828872724338 * dimension() : 0.0;
}

Objective TestFunctionProblem::Evaluate(const double* x) const {
  const int D = dimension();
  double v = 0;
  switch (f_) {
    case TestFunction::kSphere:
      for (int i = 0; i < D; ++i) v += x[i] * x[i];
      break;
    case TestFunction::kRosenbrock:
      for (int i = 0; i + 1 < D; ++i) {
        const double a = x[i + 1] - x[i] * x[i], b = 1 - x[i];
        v += 100 * a * a + b * b;
      }
      break;
    case TestFunction::kAckley: {
      double s2 = 0, sc = 0;
      for (int i = 0; i < D; ++i) {
        s2 += x[i] * x[i];
        sc += std::cos(2 * M_PI * x[i]);
      }
      v = -20 * std::exp(-0.2 * std::sqrt(s2 / D)) - std::exp(sc / D) + 20 + M_E;
      break;
    }
    case TestFunction::kSchwefel:
      for (int i = 0; i < D; ++i) v -= x[i] * std::sin(std::sqrt(std::abs(x[i])));
      break;
  }
  Objective o;
  o.J = v;
  return o;
}

}  // namespace apiary
