// libFuzzer target: a plan file's text (ParseDecisionVector, what `apiary evaluate` reads)
// against the problem of config/scenarios/paper_v5.yaml, then the objective of an accepted
// decision vector (what `apiary evaluate` prints first).
//
// APIARY_FUZZ_STRICT=1 also holds the errors to the letter of docs: each names the file
// first and echoes at most a few dozen characters of the input (result_json.hpp).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "apiary/app/result_json.hpp"
#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"
#include "fuzz_support.hpp"
#include "fuzz_v5.hpp"

using namespace apiary;

namespace {

const char* kSource = "fuzz/plan.json";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const FormationProblem& problem = fuzz::V5Problem();
  const std::string text(reinterpret_cast<const char*>(data), size);
  Eigen::VectorXd x;
  try {
    x = app::ParseDecisionVector(text, kSource, problem);
  } catch (const std::runtime_error& e) {
    if (fuzz::Strict()) {
      const std::string m = e.what();
      if (m.rfind(std::string(kSource) + ": ", 0) != 0)
        fuzz::Finding("ParseDecisionVector (strict)", "error does not name the file: " + m);
      if (m.size() > 400)
        fuzz::Finding("ParseDecisionVector (strict)",
                      "error echoes " + std::to_string(m.size()) + " characters: " + m);
    }
    return 0;
  } catch (const std::invalid_argument&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::Finding("ParseDecisionVector", "escaped " + fuzz::TypeName(typeid(e)) + ": " + e.what());
  } catch (...) {
    fuzz::Finding("ParseDecisionVector", "escaped a non-std exception");
  }
  if (x.size() != problem.dimension()) {
    fuzz::Finding("ParseDecisionVector", "accepted a vector of the wrong size");
  }
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    if (!(x[j] >= problem.lower()[j] && x[j] <= problem.upper()[j]))
      fuzz::Finding("ParseDecisionVector", "accepted a value outside its bound");
  }
  fuzz::Guard("Evaluate(accepted decision vector)", [&] { problem.Evaluate(x.data()); });
  return 0;
}
