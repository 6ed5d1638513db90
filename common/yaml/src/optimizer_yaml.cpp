#include <cstdlib>

#include "yaml_reader.hpp"

namespace apiary {

std::string ReadConfigFile(const std::string& path);

namespace {

OptimizerPreset Parse(const YAML::Node& root, detail::SourceMap& src) {
  detail::YamlReader r(root, "", &src);
  OptimizerPreset p;
  OptimizerSettings& s = p.settings;
  p.default_optimizer = r.Str("optimizer");

  auto budget = r.Map("budget");
  if (budget.Has("cycles")) p.cycles = budget.Int("cycles");
  if (budget.Has("evaluations")) p.evaluations = budget.Int("evaluations");
  if (p.cycles.has_value() == p.evaluations.has_value()) {
    r.Fail("budget", "must give exactly one of cycles or evaluations");
  }
  // The same bounds as --cycles and --evals (run_options.cpp).
  if (p.cycles && (*p.cycles < 0 || *p.cycles > 100000000LL))
    budget.Fail("cycles", "= " + std::to_string(*p.cycles) + ": must lie in [0, 100000000]");
  if (p.evaluations && (*p.evaluations < 1 || *p.evaluations > 100000000000LL)) {
    budget.Fail("evaluations",
                "= " + std::to_string(*p.evaluations) + ": must lie in [1, 100000000000]");
  }
  budget.Finish();

  auto a = r.Map("abc");
  s.abc.food_sources = a.Int32("food_sources");
  s.abc.onlookers = a.Int32("onlookers");
  s.abc.limit = a.Int32("limit");
  for (const char* key : {"mr_min", "mr_max"}) {
    const std::string v = a.Str(key);
    std::optional<double> rate;
    if (v != "paper") {
      // strtod, not stod: a subnormal such as 1e-320 is a number (the core then says why
      // it is too small), not a parse error.
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size()) {
        a.Fail(key, "= '" + Abbreviate(v) +
                        "': must be a number in (0, 1] or 'paper' (Eq. 24: 1/D for mr_min, 2/D for "
                        "mr_max)");
      }
      rate = d;
    }
    (std::string(key) == "mr_min" ? s.abc.mr_min : s.abc.mr_max) = rate;
  }
  s.abc.batch_synchronous = a.Bool("batch_synchronous");
  s.abc.sequential_batch = a.Int32("sequential_batch");
  a.Finish();

  auto ps = r.Map("pso");
  s.pso.particles = ps.Int32("particles");
  s.pso.c1 = ps.Real("c1");
  s.pso.c2 = ps.Real("c2");
  s.pso.inertia = ps.Real("inertia");
  s.pso.velocity_clamp = ps.Real("velocity_clamp");
  ps.Finish();

  auto g = r.Map("ga");
  s.ga.population = g.Int32("population");
  s.ga.p_crossover = g.Real("p_crossover");
  s.ga.p_mutation = g.Real("p_mutation");
  s.ga.beta = g.Real("beta");
  s.ga.rho = g.Real("rho");
  g.Finish();

  auto h = r.Map("hpsoga");
  s.hpsoga.p_breed = h.Real("p_breed");
  h.Finish();

  auto c = r.Map("cmaes");
  s.cmaes.population = c.Int32("population");
  s.cmaes.sigma0 = c.Real("sigma0");
  s.cmaes.restarts = c.Bool("restarts");
  s.cmaes.max_restarts = c.Int32("max_restarts");
  c.Finish();

  auto hy = r.Map("hybrid");
  s.hybrid.sigma0 = hy.Real("sigma0");
  s.hybrid.sources = hy.Int32("sources");
  hy.Finish();

  auto in = r.Map("init");
  s.init.trim_fraction = in.Real("trim_fraction");
  s.init.trim_spread = in.Real("trim_spread");
  in.Finish();
  s.hpsoga.pso = s.pso;  // "the rest are same as GA and PSO" (Table 4)
  s.hpsoga.ga = s.ga;
  r.Finish();

  try {
    ValidateSettings(s);
  } catch (const ValidationError& e) {
    std::string field = e.field();
    // hpsoga.pso and hpsoga.ga are copies of pso and ga: report them where they were written.
    if (field.rfind("hpsoga.pso", 0) == 0 || field.rfind("hpsoga.ga", 0) == 0)
      field = field.substr(7);
    src.Fail(e.value().empty() ? ValidationError(field, e.rule())
                               : ValidationError(field, e.value(), e.rule()));
  }
  bool known = false;
  for (const auto& n : OptimizerNames()) known = known || n == p.default_optimizer;
  if (!known)
    src.Fail(src.LineOf("optimizer"),
             "optimizer = '" + p.default_optimizer + "': not a known optimizer");
  return p;
}

}  // namespace

OptimizerPreset LoadOptimizerPresetString(const std::string& yaml, const std::string& source_name) {
  detail::SourceMap src;
  src.file = source_name;
  return Parse(detail::ParseYaml(yaml, src), src);
}

OptimizerPreset LoadOptimizerPresetFile(const std::string& path) {
  return LoadOptimizerPresetString(ReadConfigFile(path), path);
}

}  // namespace apiary
