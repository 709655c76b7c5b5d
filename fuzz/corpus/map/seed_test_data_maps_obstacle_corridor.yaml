# A straight corridor with a box standing in it, for the navigation tests (obstacle avoidance,
# lamp pass points, door speeds). Valid; check_map must accept it.
#
#   west (0,0) ==L01 L02 [box] L03==> mid (6,0) ==L04 L05==> east (12,0)
#                                      |
#                                   lab_door (6,-1.5)
#
# The box (0.6 m x 0.4 m) stands between L02 and L03, a little right of the edge line; the
# pillar is beside the corridor, clear of every path.
frame_id: map
ceiling_height: 2.90
lamp_size: {length: 1.20, width: 0.30}

lamps:
  - {id: L01, x: 1.2, y: 0.0, yaw: 1.5707963}
  - {id: L02, x: 3.6, y: 0.0, yaw: 1.5707963}
  - {id: L03, x: 6.0, y: 0.0, yaw: 1.5707963}
  - {id: L04, x: 8.4, y: 0.0, yaw: 1.5707963}
  - {id: L05, x: 10.8, y: 0.0, yaw: 1.5707963}

nodes:
  - {id: west, type: end_corridor, x: 0.0, y: 0.0, yaw: 0.0}
  - {id: mid, type: corridor, x: 6.0, y: 0.0}
  - {id: east, type: end_corridor, x: 12.0, y: 0.0, yaw: 0.0}
  - {id: lab_door, type: door, x: 6.0, y: -1.5, yaw: -1.5707963}

edges:
  - {from: west, to: mid, lamps: [L01, L02, L03]}
  - {from: mid, to: east, lamps: [L04, L05]}
  - {from: mid, to: lab_door}

obstacles:
  - {id: box, polygon: [[4.5, -0.25], [5.1, -0.25], [5.1, 0.15], [4.5, 0.15]]}
  - {id: pillar, polygon: [[8.0, 2.0], [8.4, 2.0], [8.4, 2.4], [8.0, 2.4]]}
