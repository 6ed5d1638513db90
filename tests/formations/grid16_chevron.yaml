# 16 UAVs from a 4 x 4 grid into a chevron with a tail (scripts/make_formations.py; the paper's airframe and limits)
name: grid16_chevron
constraints: {d_safe_m: 5000, d_comm_m: 45000}
centre_uav: 7
uavs:
  - {id: 1, position_m: [-10500, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 2, position_m: [-3500, 0, 800], speed_mps: 200, heading_deg: 90}
  - {id: 3, position_m: [3500, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 4, position_m: [10500, 0, 800], speed_mps: 200, heading_deg: 90}
  - {id: 5, position_m: [-10500, -7000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 6, position_m: [-3500, -7000, 800], speed_mps: 200, heading_deg: 90}
  - {id: 7, position_m: [3500, -7000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 8, position_m: [10500, -7000, 800], speed_mps: 200, heading_deg: 90}
  - {id: 9, position_m: [-10500, -14000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 10, position_m: [-3500, -14000, 800], speed_mps: 200, heading_deg: 90}
  - {id: 11, position_m: [3500, -14000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 12, position_m: [10500, -14000, 800], speed_mps: 200, heading_deg: 90}
  - {id: 13, position_m: [-10500, -21000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 14, position_m: [-3500, -21000, 800], speed_mps: 200, heading_deg: 90}
  - {id: 15, position_m: [3500, -21000, 0], speed_mps: 200, heading_deg: 90}
  - {id: 16, position_m: [10500, -21000, 800], speed_mps: 200, heading_deg: 90}
target:
  offsets_m:
    - [-33000, 0, 0]
    - [-27500, 4500, 0]
    - [-22000, 9000, 0]
    - [-16500, 13500, 0]
    - [-11000, 9000, 0]
    - [-5500, 4500, 0]
    - [0, 0, 0]
    - [-33000, -6500, 0]
    - [-27500, -2000, 0]
    - [-22000, 2500, 0]
    - [-16500, 7000, 0]
    - [-11000, 2500, 0]
    - [-5500, -2000, 0]
    - [0, -6500, 0]
    - [-16500, -5500, 0]
    - [-16500, -11500, 0]
