// A worker role for the targets, without a network (OnProblem / OnBatch only).
#pragma once

#include <string>

#include "worker.hpp"

namespace apiary::fuzz {

// Defaults for every other field (domain, network, QoS, ...): the targets never call Run().
inline service::WorkerOptions Options(const std::string& name) {
  service::WorkerOptions o;
  o.name = name;
  o.threads = 1;
  return o;
}

}  // namespace apiary::fuzz
