# 20 UAVs from a wedge (rows of 2..6) into a 4 x 5 grid, 6 km apart (the mirror task).
# Written by scripts/make_scenarios.py (docs/scenarios.md); edit the script, not this file.
# Units are in the key names (m, s, deg, N); angles are converted to rad on load.
name: wedge20_grid
description: "20 UAVs from a wedge (rows of 2..6) into a 4 x 5 grid, 6 km apart (the mirror task)."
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
  d_comm_m: 45000
  formation_tolerance_m: 1   # a plan passes its certificate only with every UAV this close to its place
centre_uav: 12             # the UAV that starts nearest the centroid
# Start: a wedge, rows of 2, 3, 4, 5, 6 UAVs 6 km apart; level at 200 m/s heading +y.
uavs:
  - id: 1
    position_m: [-3000, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 2
    position_m: [3000, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 3
    position_m: [-6000, -5196, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 4
    position_m: [0, -5196, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 5
    position_m: [6000, -5196, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 6
    position_m: [-9000, -10392, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 7
    position_m: [-3000, -10392, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 8
    position_m: [3000, -10392, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 9
    position_m: [9000, -10392, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 10
    position_m: [-12000, -15588, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 11
    position_m: [-6000, -15588, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 12
    position_m: [0, -15588, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 13
    position_m: [6000, -15588, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 14
    position_m: [12000, -15588, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 15
    position_m: [-15000, -20785, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 16
    position_m: [-9000, -20785, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 17
    position_m: [-3000, -20785, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 18
    position_m: [3000, -20785, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 19
    position_m: [9000, -20785, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 20
    position_m: [15000, -20785, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
target:
  # A 4-column x 5-row grid, 6 km apart, relative to UAV12's slot; UAV i takes the slot of the
  # least total squared displacement (scripts/make_scenarios.py).
  offsets_m:
    - [-6000, 18000, 0]
    - [0, 18000, 0]
    - [-12000, 18000, 0]
    - [-6000, 12000, 0]
    - [6000, 18000, 0]
    - [-12000, 12000, 0]
    - [-6000, 6000, 0]
    - [0, 12000, 0]
    - [6000, 12000, 0]
    - [-12000, 6000, 0]
    - [-6000, 0, 0]
    - [0, 0, 0]
    - [0, 6000, 0]
    - [6000, 6000, 0]
    - [-12000, 0, 0]
    - [-12000, -6000, 0]
    - [-6000, -6000, 0]
    - [0, -6000, 0]
    - [6000, -6000, 0]
    - [6000, 0, 0]
cptd:
  segments: 5             # n_p, as the paper's V5
  dt_p_s: [1, 100]        # our choice: the paper leaves the bounds of dt_p open
  substeps: 20            # the global search model: RK4 steps per segment (the paper's reading)
  max_step_s: 0.1         # the accurate planning model: RK4 steps of at most 0.1 s
  reference_step_s: 0.0125  # the accuracy reference (certificates, the agents' flight)
objective:
  sigma1: 1.0e7           # Section 4
  sigma2: 1.0e7
  sigma3: 1.0e5
  length_unit_m: 1000     # J1, J2 in km*s and J3 in km^2 (our reading: Table 3 is in km)
  model_limits:           # our choice: where the model (1/v, 1/cos(gamma)) stops being trusted
    v_min_mps: 1
    gamma_max_deg: 85.9437  # 1.5 rad
  nonphysical:
    mode: graded          # our choice: P (2 - time inside / T), docs/objective.md; `flat`: P
    penalty: 1.0e15
