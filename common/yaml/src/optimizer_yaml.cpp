#include "yaml_reader.hpp"

namespace apiary {

std::string ReadConfigFile(const std::string& path);

namespace {

int Count(detail::YamlReader& r, const std::string& key) {
  const long long v = r.Int(key);
  if (v < 1 || v > 100000000)
    r.Fail(key, "= " + std::to_string(v) + ": must lie in [1, 100000000]");
  return static_cast<int>(v);
}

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
  if (p.cycles && *p.cycles < 0)
    budget.Fail("cycles", "= " + std::to_string(*p.cycles) + ": must be >= 0");
  if (p.evaluations && *p.evaluations < 1) {
    budget.Fail("evaluations", "= " + std::to_string(*p.evaluations) + ": must be >= 1");
  }
  budget.Finish();

  auto a = r.Map("abc");
  s.abc.food_sources = Count(a, "food_sources");
  s.abc.onlookers = Count(a, "onlookers");
  s.abc.limit = Count(a, "limit");
  for (const char* key : {"mr_min", "mr_max"}) {
    const std::string v = a.Str(key);
    std::optional<double> rate;
    if (v != "paper") {
      try {
        std::size_t used = 0;
        rate = std::stod(v, &used);
        if (used != v.size()) throw std::invalid_argument(v);
      } catch (const std::exception&) {
        a.Fail(key, "= '" + v +
                        "': must be a number in (0, 1] or 'paper' (Eq. 24: 1/D for mr_min, 2/D for "
                        "mr_max)");
      }
    }
    (std::string(key) == "mr_min" ? s.abc.mr_min : s.abc.mr_max) = rate;
  }
  s.abc.batch_synchronous = a.Bool("batch_synchronous");
  s.abc.sequential_batch = Count(a, "sequential_batch");
  a.Finish();

  auto ps = r.Map("pso");
  s.pso.particles = Count(ps, "particles");
  s.pso.c1 = ps.Real("c1");
  s.pso.c2 = ps.Real("c2");
  s.pso.inertia = ps.Real("inertia");
  s.pso.velocity_clamp = ps.Real("velocity_clamp");
  ps.Finish();

  auto g = r.Map("ga");
  s.ga.population = Count(g, "population");
  s.ga.p_crossover = g.Real("p_crossover");
  s.ga.p_mutation = g.Real("p_mutation");
  s.ga.beta = g.Real("beta");
  s.ga.rho = g.Real("rho");
  g.Finish();

  auto h = r.Map("hpsoga");
  s.hpsoga.p_breed = h.Real("p_breed");
  h.Finish();

  auto c = r.Map("cmaes");
  const long long pop = c.Int("population");
  if (pop < 0 || pop > 1000000)
    c.Fail("population", "= " + std::to_string(pop) + ": must lie in [0, 1000000] (0: 4 + 3 ln D)");
  s.cmaes.population = static_cast<int>(pop);
  s.cmaes.sigma0 = c.Real("sigma0");
  s.cmaes.restarts = c.Bool("restarts");
  const long long mr = c.Int("max_restarts");
  if (mr < 0 || mr > 30)
    c.Fail("max_restarts", "= " + std::to_string(mr) + ": must lie in [0, 30]");
  s.cmaes.max_restarts = static_cast<int>(mr);
  c.Finish();

  auto hy = r.Map("hybrid");
  s.hybrid.sigma0 = hy.Real("sigma0");
  s.hybrid.sources = Count(hy, "sources");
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
    if (field.rfind("hpsoga.pso", 0) == 0) field = field.substr(7);
    if (field.rfind("hpsoga.ga", 0) == 0) field = field.substr(7);
    src.Fail(src.LineOf(field), e.what());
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
  detail::SourceMap src{source_name, {}};
  return Parse(detail::ParseYaml(yaml, src), src);
}

OptimizerPreset LoadOptimizerPresetFile(const std::string& path) {
  return LoadOptimizerPresetString(ReadConfigFile(path), path);
}

}  // namespace apiary
