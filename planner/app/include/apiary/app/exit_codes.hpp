// The exit codes every Apiary binary uses (README, "Exit codes"; docs/configuration.md).
//   0  done: the plan passed its certificate (and, for the demo, was flown)
//   1  an error: a bad input file, an I/O or DDS failure, a run that did not do what was
//      asked (a demo whose agents did not arrive, a planner job that failed)
//   2  a bad command line (an unknown option, a value outside its rule)
//   3  the run finished but its plan is NOT CERTIFIED: it failed its certificate on the
//      accuracy reference (apiary plan, apiary evaluate, apiary-planner once)
#pragma once

#include <stdexcept>
#include <string>

namespace apiary::app {

constexpr int kExitOk = 0;
constexpr int kExitError = 1;
constexpr int kExitUsage = 2;
constexpr int kExitNotCertified = 3;

// Thrown by a command whose plan failed its certificate, after it printed the plan; the
// main prints the message and exits kExitNotCertified.
class NotCertified : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace apiary::app
