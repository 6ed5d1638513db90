// libFuzzer target: an EvalBatch_ sample (CDR payload), as a worker holding the V5's job 7
// (scalar kernel) takes it from rt/apiary/workers/<name>/batch: Worker::OnBatch, which runs
// CheckBatch and evaluates the candidates, and must never throw (Worker::Run has no
// handler). A batch of candidates inside the problem's box must be answered with a result
// the planner accepts (CheckResult): else the planner would refuse its own batch's answer.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "apiary/dds/convert.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "fuzz_support.hpp"
#include "fuzz_v5.hpp"
#include "fuzz_worker.hpp"

using namespace apiary;
namespace msg = apiary::dds::msg;

namespace {
constexpr std::uint32_t kJob = 7;

service::Worker& WorkerHoldingV5() {
  static service::Worker w = [] {
    service::Worker w(fuzz::Options("fuzz-worker"));
    if (!w.OnProblem(apiary::dds::ProblemToMsg(fuzz::V5Scenario(), kJob, Kernel::kScalar)))
      std::abort();
    return w;
  }();
  return w;
}

bool InsideTheBox(const msg::EvalBatch_& b, const FormationProblem& p) {
  const int D = p.dimension();
  for (std::size_t i = 0; i < b.candidates().size(); ++i) {
    const double v = b.candidates()[i];
    const int j = static_cast<int>(i % static_cast<std::size_t>(D));
    if (!(v >= p.lower()[j] && v <= p.upper()[j])) return false;
  }
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  service::Worker& worker = WorkerHoldingV5();
  msg::EvalBatch_ b;
  if (!fuzz::Deserialize<msg::EvalBatch_PubSubType>(data, size, b)) return 0;
  std::optional<msg::EvalResult_> r;
  fuzz::NoThrow("Worker::OnBatch", [&] { r = worker.OnBatch(b); });
  if (!r) {
    fuzz::Rejected("Worker::OnBatch", "no result (see the worker's log line)");
    return 0;
  }
  fuzz::Accepted("Worker::OnBatch");
  if (r->count() != b.count())
    fuzz::Finding("Worker::OnBatch", "the result's count is not the batch's");
  std::string why;
  fuzz::NoThrow("CheckResult", [&] { why = apiary::dds::CheckResult(*r); });
  if (!why.empty() && InsideTheBox(b, fuzz::V5Problem()))
    fuzz::Finding("Worker::OnBatch",
                  "the planner refuses the worker's answer to a batch inside "
                  "the box: " +
                      why);
  return 0;
}
