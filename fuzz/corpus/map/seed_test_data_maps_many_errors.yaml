# Invalid on purpose: one problem of each kind, for check_map and the localization node's
# refuse-to-start test. `check_map` must exit 1 and list all of them.
lamp_size: {length: 1.2, width: 0}                 # non-positive size
lamps:
  - {id: L01, x: 1.2, y: 0.0, yaw: 1.5708}
  - {id: L01, x: 3.6, y: 0.0, yaw: 1.5708}         # duplicate id
  - {id: L03, x: six, y: 0.0, yaw: 1.5708}         # wrong type
  - {id: L04, x: 8.4, y: .nan, yaw: 1.5708}        # non-finite number
  - {id: L05, x: 10.8, y: 0.0}                     # missing required key
nodes:
  - {id: home, type: end_corridor, x: 0.0, y: 0.0, yaw: 0.0}
  - {id: hall, type: lobby, x: 12.0, y: 0.0}       # unknown node type
edges:
  - {from: home, to: corner, lamps: [L01, L99]}    # unknown node, unknown lamp
