# Apiary's default preset, built into `apiary` and `apiary-planner`: the recommended
# optimiser `best` (docs/optimizers.md, chosen by `apiary compare`, docs/results.md) and
# the paper's parameters for every other algorithm. `--optimizer mabc` (or
# --preset config/optimizers/paper.yaml) gives the paper-faithful run.
# Every key is required (docs/configuration.md).
optimizer: best            # IPOP-CMA-ES with its default parameters (docs/results.md)
budget:
  evaluations: 100000      # split over --starts (4) global searches, each refined (docs/results.md)
abc:                       # used by both `abc` (basic) and `mabc` (modified)
  food_sources: 300        # N_f
  onlookers: 600           # N_p onlooker trials per cycle (our reading of "bee colony N_p = 600")
  limit: 1000              # T_l
  mr_min: paper            # Eq. 24: 1/D for the best source (or a number in (0, 1])
  mr_max: paper            # Eq. 24: 2/D for the worst source
  batch_synchronous: true  # each phase one batch (false: batches of sequential_batch)
  sequential_batch: 1      # with batch_synchronous false: candidates per batch (1: the textbook loop)
pso:                       # Table 4
  particles: 300
  c1: 2.01
  c2: 2.01
  inertia: 0.8
  velocity_clamp: 0.2      # our choice: |v_j| <= 0.2 (hi_j - lo_j); the paper gives none
ga:                        # Table 4
  population: 300
  p_crossover: 0.9
  p_mutation: 0.05         # per gene
  beta: 0.2                # our reading: the BLX-beta blend range
  rho: 1                   # our reading: the exponent of non-uniform mutation
hpsoga:                    # Table 4: "P = 0.5, the rest are same as GA and PSO"
  p_breed: 0.5             # our reading: P is the breeding probability
cmaes:                     # Apiary's addition (not in the paper): IPOP-CMA-ES
  population: 0            # lambda; 0: 4 + 3 ln D (17 for the V5)
  sigma0: 0.3              # initial step, in units of each variable's range
  restarts: true           # IPOP: restart with a doubled population on stagnation
  max_restarts: 20
hybrid:                    # Apiary's addition: modified ABC for 30% of the budget, then CMA-ES
  sigma0: 0.05             # CMA-ES step around each of the ABC's best sources
  sources: 8               # ABC sources kept as CMA-ES restart points
init:                      # physics-aware initialisation, for every optimiser
  trim_fraction: 0         # share of the initial population drawn near trim (0: the paper's uniform)
  trim_spread: 0.2
