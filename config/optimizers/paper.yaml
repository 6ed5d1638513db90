# The paper's optimiser parameters (Section 4 and Table 4): the same values `apiary` has
# built in. Copy and edit, then pass --preset FILE. Every key is required (docs/configuration.md).
optimizer: mabc            # the default algorithm: the paper's modified ABC
budget:
  cycles: 600              # T_p (Section 4); give `evaluations: N` instead for an equal-cost budget
abc:                       # used by both `abc` (basic) and `mabc` (modified)
  food_sources: 300        # N_f
  onlookers: 600           # N_p onlooker trials per cycle (our reading of "bee colony N_p = 600")
  limit: 1000              # T_l
  mr_min: paper            # Eq. 24: 1/D for the best source (or a number in (0, 1])
  mr_max: paper            # Eq. 24: 2/D for the worst source
  batch_synchronous: true  # each phase one batch (false: the textbook sequential loop)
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
