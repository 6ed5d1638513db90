// The optimisation problem seam: a box-bounded objective that can be evaluated one
// candidate at a time or a batch at a time.
#pragma once

#include <string>

#include <Eigen/Core>

#include "apiary/rng.hpp"

namespace apiary {

// One evaluation's result. For the formation problem every part is filled; a benchmark
// function fills J only. Every value is finite for any candidate inside the bounds.
struct Objective {
  double J = 0;                  // the objective minimised (Eq. 22)
  double J1 = 0;                 // collision penalty integral (length_unit * s)
  double J2 = 0;                 // communication penalty integral (length_unit * s)
  double J3 = 0;                 // terminal formation error (length_unit^2; with matched
                                 // terminal velocities also |tau dV|^2, scenario.hpp)
  double T = 0;                  // manoeuvre time n_p * dt_p (s)
  bool in_model = true;          // the rollout never left the model limits
  double time_in_model_s = 0;    // how long it stayed inside them
  double formation_error_m = 0;  // max over UAVs of the terminal position error (m)

  bool feasible() const { return in_model && J1 == 0 && J2 == 0; }
};

// Candidates are the columns of a matrix (dimension x count).
using CandidateBatch = Eigen::MatrixXd;

class Problem {
 public:
  virtual ~Problem() = default;
  virtual std::string name() const = 0;
  virtual int dimension() const = 0;
  virtual const Eigen::VectorXd& lower() const = 0;
  virtual const Eigen::VectorXd& upper() const = 0;
  // x points at dimension() values.
  virtual Objective Evaluate(const double* x) const = 0;
  // Evaluates columns [begin, end) of X into out[0 .. end-begin). The default calls
  // Evaluate per column; a problem with a faster batch kernel overrides it.
  virtual void EvaluateRange(const CandidateBatch& X, int begin, int end, Objective* out) const;
  // A candidate near trim (physics-aware initialisation), drawn with `rng` at relative
  // spread `spread`; false if the problem has no notion of trim (the default).
  virtual bool SampleNearTrim(Rng& rng, double spread, Eigen::Ref<Eigen::VectorXd> x) const;
};

}  // namespace apiary
