# 8 UAVs from two columns into a diamond (scripts/make_formations.py; the paper's airframe and limits)
name: columns8_diamond
constraints: {d_safe_m: 5000, d_comm_m: 45000}
centre_uav: 5
uavs:
  - {id: 1, position_m: [-6000, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 2, position_m: [6000, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 3, position_m: [-6000, -7000, -1000], speed_mps: 200, heading_deg: 90}
  - {id: 4, position_m: [6000, -7000, -1000], speed_mps: 200, heading_deg: 90}
  - {id: 5, position_m: [-6000, -14000, -2000], speed_mps: 200, heading_deg: 90}
  - {id: 6, position_m: [6000, -14000, -2000], speed_mps: 200, heading_deg: 90}
  - {id: 7, position_m: [-6000, -21000, -3000], speed_mps: 200, heading_deg: 90}
  - {id: 8, position_m: [6000, -21000, -3000], speed_mps: 200, heading_deg: 90}
target:
  offsets_m:
    - [0, 10000, 0]
    - [16000, -6000, 0]
    - [0, -22000, 0]
    - [-16000, -6000, 0]
    - [0, 0, 0]
    - [6000, -6000, 0]
    - [0, -12000, 0]
    - [-6000, -6000, 0]
