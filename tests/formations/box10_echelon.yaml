# 10 UAVs from a 2 x 5 box into two echelons (scripts/make_formations.py; the paper's airframe and limits)
name: box10_echelon
constraints: {d_safe_m: 5000, d_comm_m: 45000}
centre_uav: 1
uavs:
  - {id: 1, position_m: [-14000, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 2, position_m: [-7000, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 3, position_m: [0, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 4, position_m: [7000, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 5, position_m: [14000, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 6, position_m: [-14000, -8000, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 7, position_m: [-7000, -8000, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 8, position_m: [0, -8000, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 9, position_m: [7000, -8000, 1000], speed_mps: 200, heading_deg: 90}
  - {id: 10, position_m: [14000, -8000, 1000], speed_mps: 200, heading_deg: 90}
target:
  offsets_m:
    - [0, 0, 0]
    - [4000, -3100, 0]
    - [8000, -6200, 0]
    - [12000, -9300, 0]
    - [16000, -12400, 0]
    - [0, -7000, 0]
    - [4000, -10100, 0]
    - [8000, -13200, 0]
    - [12000, -16300, 0]
    - [16000, -19400, 0]
