# The paper's V5 (paper_v5.yaml) with matched terminal velocities, Apiary's extension: every
# UAV must also end with the centre UAV's velocity vector, so that the V flies on as one
# after arrival (the paper's problem leaves the terminal velocities free, and its V drifts
# apart while it holds). docs/objective.md, "Matched terminal velocities".
# Units are in the key names (m, s, deg, N); angles are converted to rad on load.
name: paper_v5_match
description: "The paper's V5 (Table 3), every UAV ending with the centre's velocity."
airframe:                 # Section 4 of the paper
  gravity_mps2: 9.81
  air_density_kgpm3: 1.29
  wing_area_m2: 21.5
  drag_coefficient: 0.08
  weight_n: 5000
control_bounds:           # Table 5, per segment
  thrust_n: [1, 200000]
  load_factor: [-10, 20]
  roll_deg: [-90, 90]
constraints:
  d_safe_m: 5000
  d_comm_m: 45000          # Section 4: 45 km
  formation_tolerance_m: 1   # a plan passes its certificate only with every UAV this close to its place
centre_uav: 3             # the formation's centre UAV m (J3 is relative to it)
# Initial positions: Table 3 (km, relative to UAV3, which starts at the origin).
# Our choice (the paper says 'arbitrary'): every UAV starts at 200 m/s, level, heading +y.
uavs:
  - id: 1
    position_m: [-17000, -40000, -4000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 2
    position_m: [-15000, -20000, -2000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 3
    position_m: [0, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 4
    position_m: [15000, -20000, 2000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 5
    position_m: [15000, -40000, 4000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
target:
  # Target offsets: Table 3's terminal positions relative to UAV3.
  # One offset per UAV, in the order of `uavs`, relative to the centre UAV (m).
  offsets_m:
    - [-20000, 20000, 0]
    - [-10000, 10000, 0]
    - [0, 0, 0]
    - [-10000, -10000, 0]
    - [-20000, -20000, 0]
  velocity: match          # free (the paper) or match: every UAV ends with the centre's velocity
  velocity_tolerance_mps: 1  # a plan passes its certificate only with every |V_i - V_centre| <= this
cptd:
  segments: 5             # n_p (Table 4's Dim = 76 = 3*5*5 + 1)
  dt_p_s: [1, 100]        # our choice: the paper leaves the bounds of dt_p open
  substeps: 20            # the global search model: RK4 steps per segment (the paper's reading)
  max_step_s: 0.1         # the accurate planning model: RK4 steps of at most 0.1 s
  reference_step_s: 0.0125  # the accuracy reference (certificates, the agents' flight)
objective:
  sigma1: 1.0e7           # Section 4
  sigma2: 1.0e7
  sigma3: 1.0e5
  length_unit_m: 1000     # J1, J2 in km*s and J3 in km^2 (our reading: Table 3 is in km)
  velocity_weight_s: 10   # J3 adds |10 s x (V_i - V_centre)|^2: a velocity error as the distance it opens in 10 s
  model_limits:           # our choice: where the model (1/v, 1/cos(gamma)) stops being trusted
    v_min_mps: 1
    gamma_max_deg: 85.9437  # 1.5 rad
  nonphysical:
    mode: graded          # our choice: P (2 - time inside / T), docs/objective.md; `flat`: P
    penalty: 1.0e15
