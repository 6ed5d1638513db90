// The registry of optimisers. Adding one: its class in a file of its own (see
// docs/architecture.md, "add an optimiser"), its factory declared and listed here. Presets,
// `apiary compare`, request validation and the tests walk this list.
#include <memory>

#include "algorithms.hpp"
#include "apiary/optimizer.hpp"

namespace apiary {
namespace {

template <class O, class S>
std::unique_ptr<Optimizer> WithInit(std::unique_ptr<O> o, const S& init) {
  o->set_init(init);
  return o;
}

std::unique_ptr<Optimizer> MakeAbcVariant(bool modified, const OptimizerSettings& s,
                                          const Problem& p, std::uint64_t seed) {
  AbcSettings a = s.abc;
  a.modified = modified;
  return WithInit(std::make_unique<detail::Abc>(p, a, seed), s.init);
}

std::unique_ptr<Optimizer> MakeMabc(const OptimizerSettings& s, const Problem& p,
                                    std::uint64_t seed) {
  return MakeAbcVariant(true, s, p, seed);
}
std::unique_ptr<Optimizer> MakeAbc(const OptimizerSettings& s, const Problem& p,
                                   std::uint64_t seed) {
  return MakeAbcVariant(false, s, p, seed);
}
std::unique_ptr<Optimizer> MakePso(const OptimizerSettings& s, const Problem& p,
                                   std::uint64_t seed) {
  return WithInit(std::make_unique<detail::Pso>(p, s.pso, seed), s.init);
}
std::unique_ptr<Optimizer> MakeGa(const OptimizerSettings& s, const Problem& p,
                                  std::uint64_t seed) {
  return WithInit(std::make_unique<detail::Ga>(p, s.ga, seed), s.init);
}
std::unique_ptr<Optimizer> MakeHpsoga(const OptimizerSettings& s, const Problem& p,
                                      std::uint64_t seed) {
  return WithInit(std::make_unique<detail::Hpsoga>(p, s.hpsoga, seed), s.init);
}
std::unique_ptr<Optimizer> MakeCmaes(const OptimizerSettings& s, const Problem& p,
                                     std::uint64_t seed) {
  return WithInit(std::make_unique<detail::Cmaes>(p, s.cmaes, seed), s.init);
}
std::unique_ptr<Optimizer> MakeHybrid(const OptimizerSettings& s, const Problem& p,
                                      std::uint64_t seed) {
  return WithInit(std::make_unique<detail::Hybrid>(p, s, seed), s.init);
}
std::unique_ptr<Optimizer> MakeBest(const OptimizerSettings& s, const Problem& p,
                                    std::uint64_t seed) {
  const OptimizerSettings b = BestSettings(s);
  return WithInit(std::make_unique<detail::Cmaes>(p, b.cmaes, seed), b.init);
}

}  // namespace

const std::vector<OptimizerEntry>& OptimizerRegistry() {
  static const std::vector<OptimizerEntry> registry = {
      {"mabc", "the paper's modified ABC (adaptive modification rate, Eq. 24)", MakeMabc},
      {"abc", "basic ABC (Karaboga): one parameter per employed move", MakeAbc},
      {"pso", "particle swarm (Table 4)", MakePso},
      {"ga", "real-coded GA: tournament, BLX-beta, non-uniform mutation", MakeGa},
      {"hpsoga", "PSO with breeding (HPSOGA, Duan et al. 2013)", MakeHpsoga},
      {"cmaes", "IPOP-CMA-ES", MakeCmaes},
      {"hybrid", "modified ABC, then CMA-ES from its best sources", MakeHybrid},
      {"best", "Apiary's recommended global search (docs/optimizers.md)", MakeBest},
  };
  return registry;
}

const std::vector<std::string>& OptimizerNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const OptimizerEntry& e : OptimizerRegistry()) n.push_back(e.name);
    return n;
  }();
  return names;
}

}  // namespace apiary
