# 12 UAVs from a ring into two staggered rows (scripts/make_formations.py; the paper's airframe and limits)
name: ring12_rows
constraints: {d_safe_m: 5000, d_comm_m: 45000}
centre_uav: 3
uavs:
  - {id: 1, position_m: [18000, 0, -1000], speed_mps: 200, heading_deg: 90}
  - {id: 2, position_m: [15588, 9000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 3, position_m: [9000, 15588, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 4, position_m: [0, 18000, -1000], speed_mps: 200, heading_deg: 90}
  - {id: 5, position_m: [-9000, 15588, 0], speed_mps: 200, heading_deg: 90}
  - {id: 6, position_m: [-15588, 9000, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 7, position_m: [-18000, 0, -1000], speed_mps: 200, heading_deg: 90}
  - {id: 8, position_m: [-15588, -9000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 9, position_m: [-9000, -15588, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 10, position_m: [-0, -18000, -1000], speed_mps: 200, heading_deg: 90}
  - {id: 11, position_m: [9000, -15588, 0], speed_mps: 200, heading_deg: 90}
  - {id: 12, position_m: [15588, -9000, 1000], speed_mps: 200, heading_deg: 90}
target:
  offsets_m:
    - [-12000, 0, 0]
    - [-6000, 0, 0]
    - [0, 0, 0]
    - [6000, 0, 0]
    - [12000, 0, 0]
    - [18000, 0, 0]
    - [-9000, -6000, 0]
    - [-3000, -6000, 0]
    - [3000, -6000, 0]
    - [9000, -6000, 0]
    - [15000, -6000, 0]
    - [21000, -6000, 0]
