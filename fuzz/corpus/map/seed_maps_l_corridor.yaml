# L-shaped corridor used by the localization regression tests: a 12 m leg along +x,
# a corner, and a 9.6 m leg along +y ending at a door. Lamps every 2.4 m with their long axis
# across the corridor; L05 hangs over the corner and belongs to both legs.
#
#                      end (12, 9.6), door, yaw +pi/2   L09
#                       ||                              L08
#                       ||                              L07
#                       ||                              L06
#   start ==L01..L04==> corner (12, 0)                  L05 (over the corner)
#   (0,0), yaw 0
frame_id: map
ceiling_height: 2.90
lamp_size: {length: 1.20, width: 0.30}

lamps:
  - {id: L01, x: 2.4, y: 0.0, yaw: 1.5707963}
  - {id: L02, x: 4.8, y: 0.0, yaw: 1.5707963}
  - {id: L03, x: 7.2, y: 0.0, yaw: 1.5707963}
  - {id: L04, x: 9.6, y: 0.0, yaw: 1.5707963}
  - {id: L05, x: 12.0, y: 0.0, yaw: 1.5707963}
  - {id: L06, x: 12.0, y: 2.4, yaw: 0.0}
  - {id: L07, x: 12.0, y: 4.8, yaw: 0.0}
  - {id: L08, x: 12.0, y: 7.2, yaw: 0.0}
  - {id: L09, x: 12.0, y: 9.6, yaw: 0.0}

nodes:
  - {id: start, type: end_corridor, x: 0.0, y: 0.0, yaw: 0.0}
  - {id: corner, type: corner, x: 12.0, y: 0.0}
  - {id: end, type: door, x: 12.0, y: 9.6, yaw: 1.5707963}

edges:
  - {from: start, to: corner, lamps: [L01, L02, L03, L04, L05]}
  - {from: corner, to: end, lamps: [L05, L06, L07, L08, L09]}
