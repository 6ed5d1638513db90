# 6 UAVs from line abreast into a hexagon (scripts/make_formations.py; the paper's airframe and limits)
name: line6_hexagon
constraints: {d_safe_m: 5000, d_comm_m: 45000}
centre_uav: 1
uavs:
  - {id: 1, position_m: [-17500, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 2, position_m: [-10500, 0, 1500], speed_mps: 200, heading_deg: 90}
  - {id: 3, position_m: [-3500, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 4, position_m: [3500, 0, 1500], speed_mps: 200, heading_deg: 90}
  - {id: 5, position_m: [10500, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 6, position_m: [17500, 0, 1500], speed_mps: 200, heading_deg: 90}
target:
  offsets_m:
    - [0, 0, 0]
    - [-5000, 8660, 0]
    - [-15000, 8660, 0]
    - [-20000, 0, 0]
    - [-15000, -8660, 0]
    - [-5000, -8660, 0]
