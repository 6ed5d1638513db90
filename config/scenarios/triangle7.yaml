# Figure 10: 7 UAVs into a triangle. The paper gives no numbers for this scenario.
# Units are in the key names (m, s, deg, N); angles are converted to rad on load.
name: triangle7
description: "7 UAVs into a triangle at one altitude (Figure 10)."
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
centre_uav: 4             # the formation's centre UAV m (J3 is relative to it)
# Our choice of start: an inverted V stepped in altitude, 1 km per place, relative to UAV4 at the origin.
# Our choice (the paper says 'arbitrary'): every UAV starts at 200 m/s, level, heading +y.
uavs:
  - id: 1
    position_m: [-12000, -30000, -3000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 2
    position_m: [-8000, -20000, -2000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 3
    position_m: [-4000, -10000, -1000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 4
    position_m: [0, 0, 0]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 5
    position_m: [4000, -10000, 1000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 6
    position_m: [8000, -20000, 2000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
  - id: 7
    position_m: [12000, -30000, 3000]
    speed_mps: 200
    flight_path_deg: 0
    heading_deg: 90
target:
  # Our choice of target: a triangle pointing +y with UAV4 at its apex, a 24 km base 20 km behind it, at one altitude.
  # One offset per UAV, in the order of `uavs`, relative to the centre UAV (m).
  offsets_m:
    - [-12000, -20000, 0]
    - [-6000, -10000, 0]
    - [-4000, -20000, 0]
    - [0, 0, 0]
    - [4000, -20000, 0]
    - [6000, -10000, 0]
    - [12000, -20000, 0]
cptd:
  segments: 5             # n_p (as for the V5: Table 4 gives Dim only for N = 5)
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
