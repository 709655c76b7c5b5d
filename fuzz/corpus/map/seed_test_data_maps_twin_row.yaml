# Twin-row corridor for association tests: two parallel rows of identical lamps 1.2 m apart
# (y = +-0.6), evenly spaced every 2.4 m along a 19.2 m corridor, long axes along the corridor.
# Every lamp has a twin 1.2 m across and neighbours 2.4 m along: only the predicted position tells
# them apart. L10/R10 are the row ends at x = 21.6 (the far node).
#
#   L01 ... L09   (y = +0.6)
#   start ==============> end (21.6, 0)
#   R01 ... R09   (y = -0.6)
frame_id: map
ceiling_height: 2.90
lamp_size: {length: 1.20, width: 0.30}

lamps:
  - {id: L01, x: 1.2, y: 0.6, yaw: 0.0}
  - {id: L02, x: 3.6, y: 0.6, yaw: 0.0}
  - {id: L03, x: 6.0, y: 0.6, yaw: 0.0}
  - {id: L04, x: 8.4, y: 0.6, yaw: 0.0}
  - {id: L05, x: 10.8, y: 0.6, yaw: 0.0}
  - {id: L06, x: 13.2, y: 0.6, yaw: 0.0}
  - {id: L07, x: 15.6, y: 0.6, yaw: 0.0}
  - {id: L08, x: 18.0, y: 0.6, yaw: 0.0}
  - {id: L09, x: 20.4, y: 0.6, yaw: 0.0}
  - {id: R01, x: 1.2, y: -0.6, yaw: 0.0}
  - {id: R02, x: 3.6, y: -0.6, yaw: 0.0}
  - {id: R03, x: 6.0, y: -0.6, yaw: 0.0}
  - {id: R04, x: 8.4, y: -0.6, yaw: 0.0}
  - {id: R05, x: 10.8, y: -0.6, yaw: 0.0}
  - {id: R06, x: 13.2, y: -0.6, yaw: 0.0}
  - {id: R07, x: 15.6, y: -0.6, yaw: 0.0}
  - {id: R08, x: 18.0, y: -0.6, yaw: 0.0}
  - {id: R09, x: 20.4, y: -0.6, yaw: 0.0}

nodes:
  - {id: start, type: end_corridor, x: 0.0, y: 0.0, yaw: 0.0}
  - {id: middle, type: corridor, x: 10.8, y: 0.0}
  - {id: end, type: end_corridor, x: 21.6, y: 0.0, yaw: 0.0}

edges:
  - {from: start, to: middle, lamps: [L01, R01, L02, R02, L03, R03, L04, R04, L05, R05]}
  - {from: middle, to: end, lamps: [L06, R06, L07, R07, L08, R08, L09, R09]}
