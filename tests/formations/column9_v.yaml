# 9 UAVs from a loose column into a V (scripts/make_formations.py; the paper's airframe and limits)
name: column9_v
constraints: {d_safe_m: 5000, d_comm_m: 45000}
centre_uav: 5
uavs:
  - {id: 1, position_m: [0, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 2, position_m: [-2000, -5000, 500], speed_mps: 200, heading_deg: 90}
  - {id: 3, position_m: [4000, -10000, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 4, position_m: [0, -15000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 5, position_m: [2000, -20000, 500], speed_mps: 200, heading_deg: 90}
  - {id: 6, position_m: [-4000, -25000, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 7, position_m: [0, -30000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 8, position_m: [-2000, -35000, 500], speed_mps: 200, heading_deg: 90}
  - {id: 9, position_m: [4000, -40000, 1000], speed_mps: 200, heading_deg: 90}
target:
  offsets_m:
    - [-22000, -20000, 0]
    - [-16500, -15000, 0]
    - [-11000, -10000, 0]
    - [-5500, -5000, 0]
    - [0, 0, 0]
    - [5500, -5000, 0]
    - [11000, -10000, 0]
    - [16500, -15000, 0]
    - [22000, -20000, 0]
