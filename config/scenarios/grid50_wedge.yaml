# 50 UAVs from a 5 x 10 grid into a wedge (rows of 4..9 and 11), 4 km apart, one altitude.
# Written by scripts/make_scenarios.py (docs/scenarios.md); edit the script, not this file.
# Units are in the key names (m, s, deg, N); angles are converted to rad on load.
name: grid50_wedge
description: "50 UAVs from a 5 x 10 grid into a wedge (rows of 4..9 and 11), 4 km apart, one altitude."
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
  d_safe_m: 2000
  d_comm_m: 45000
  formation_tolerance_m: 1   # a plan passes its certificate only with every UAV this close to its place
centre_uav: 23             # the UAV that starts nearest the centroid
# Start: a 5-column x 10-row grid, 4 km apart; level at 200 m/s heading +y.
uavs:
  - id: 1
    position_m: [-8000, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 2
    position_m: [-4000, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 3
    position_m: [0, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 4
    position_m: [4000, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 5
    position_m: [8000, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 6
    position_m: [-8000, -4000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 7
    position_m: [-4000, -4000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 8
    position_m: [0, -4000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 9
    position_m: [4000, -4000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 10
    position_m: [8000, -4000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 11
    position_m: [-8000, -8000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 12
    position_m: [-4000, -8000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 13
    position_m: [0, -8000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 14
    position_m: [4000, -8000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 15
    position_m: [8000, -8000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 16
    position_m: [-8000, -12000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 17
    position_m: [-4000, -12000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 18
    position_m: [0, -12000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 19
    position_m: [4000, -12000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 20
    position_m: [8000, -12000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 21
    position_m: [-8000, -16000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 22
    position_m: [-4000, -16000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 23
    position_m: [0, -16000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 24
    position_m: [4000, -16000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 25
    position_m: [8000, -16000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 26
    position_m: [-8000, -20000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 27
    position_m: [-4000, -20000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 28
    position_m: [0, -20000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 29
    position_m: [4000, -20000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 30
    position_m: [8000, -20000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 31
    position_m: [-8000, -24000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 32
    position_m: [-4000, -24000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 33
    position_m: [0, -24000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 34
    position_m: [4000, -24000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 35
    position_m: [8000, -24000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 36
    position_m: [-8000, -28000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 37
    position_m: [-4000, -28000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 38
    position_m: [0, -28000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 39
    position_m: [4000, -28000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 40
    position_m: [8000, -28000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 41
    position_m: [-8000, -32000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 42
    position_m: [-4000, -32000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 43
    position_m: [0, -32000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 44
    position_m: [4000, -32000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 45
    position_m: [8000, -32000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 46
    position_m: [-8000, -36000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 47
    position_m: [-4000, -36000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 48
    position_m: [0, -36000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 49
    position_m: [4000, -36000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 50
    position_m: [8000, -36000, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
target:
  # A wedge, rows of 4, 5, 6, 7, 8, 9, 11 UAVs 4 km apart, relative to UAV23's slot; UAV i takes the slot of the
  # least total squared displacement (scripts/make_scenarios.py).
  offsets_m:
    - [-10000, 10392, 0]
    - [-8000, 13856, 0]
    - [-4000, 13856, 0]
    - [0, 13856, 0]
    - [4000, 13856, 0]
    - [-8000, 6928, 0]
    - [-6000, 10392, 0]
    - [-2000, 10392, 0]
    - [2000, 10392, 0]
    - [6000, 10392, 0]
    - [-12000, 6928, 0]
    - [-4000, 6928, 0]
    - [0, 6928, 0]
    - [4000, 6928, 0]
    - [8000, 6928, 0]
    - [-14000, 3464, 0]
    - [-10000, 3464, 0]
    - [-2000, 3464, 0]
    - [6000, 3464, 0]
    - [10000, 3464, 0]
    - [-12000, 0, 0]
    - [-6000, 3464, 0]
    - [0, 0, 0]
    - [2000, 3464, 0]
    - [8000, 0, 0]
    - [-16000, 0, 0]
    - [-8000, 0, 0]
    - [-4000, 0, 0]
    - [4000, 0, 0]
    - [12000, 0, 0]
    - [-14000, -3464, 0]
    - [-10000, -3464, 0]
    - [-6000, -3464, 0]
    - [2000, -3464, 0]
    - [14000, -3464, 0]
    - [-18000, -3464, 0]
    - [-14000, -6928, 0]
    - [-2000, -3464, 0]
    - [6000, -3464, 0]
    - [10000, -3464, 0]
    - [-18000, -6928, 0]
    - [-10000, -6928, 0]
    - [2000, -6928, 0]
    - [6000, -6928, 0]
    - [14000, -6928, 0]
    - [-22000, -6928, 0]
    - [-6000, -6928, 0]
    - [-2000, -6928, 0]
    - [10000, -6928, 0]
    - [18000, -6928, 0]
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
