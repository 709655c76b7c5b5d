# The faculty passageway of the paper (Fig. 1 / Fig. 9), as an augmented topological map.
# Format: README "Map file" (validate with `rosrun ceiling_lamp_nav check_map maps/faculty.yaml`).
#
# Layout (map frame, metres; +x east, +y north):
#
#   home ==L01..L05==> lab_junction ==L06..L09==> corner
#  (0,0)                (12,0)                    (21.6,0)
#                          |                         ||  L10 L11
#                       lab_door (12,-1.2)           ||
#                          |  L21                 storage_junction (21.6,-6) -- storage_door (22.8,-6)
#                      robotics_lab (12,-6) L22      ||  L12 (over the junction) L13 L14
#                                                    ||
#        west_end (14.4,-12) <==L18..L20== t_junction (21.6,-12) ==L15..L17==> office_door (28.8,-12)
#
# The robot starts at home facing +x, counts the lamps along the corridor and, after the 5th,
# turns right through lab_door into the robotics laboratory (paper, section V). Lamps hang every
# 2.4 m with their long axis ACROSS the corridor. The camera sits about 0.4 m above the floor, so
# the lamps are about 2.5 m from it, as in the paper.
frame_id: map
ceiling_height: 2.90
lamp_size: {length: 1.20, width: 0.30}

lamps:
  # main corridor, along +x (lamps across it: yaw pi/2)
  - {id: L01, x: 1.2, y: 0.0, yaw: 1.5707963}
  - {id: L02, x: 3.6, y: 0.0, yaw: 1.5707963}
  - {id: L03, x: 6.0, y: 0.0, yaw: 1.5707963}
  - {id: L04, x: 8.4, y: 0.0, yaw: 1.5707963}
  - {id: L05, x: 10.8, y: 0.0, yaw: 1.5707963}
  - {id: L06, x: 13.2, y: 0.0, yaw: 1.5707963}
  - {id: L07, x: 15.6, y: 0.0, yaw: 1.5707963}
  - {id: L08, x: 18.0, y: 0.0, yaw: 1.5707963}
  - {id: L09, x: 20.4, y: 0.0, yaw: 1.5707963}
  # second corridor, along -y after the corner (lamps across it: yaw 0)
  - {id: L10, x: 21.6, y: -1.2, yaw: 0.0}
  - {id: L11, x: 21.6, y: -3.6, yaw: 0.0}
  - {id: L12, x: 21.6, y: -6.0, yaw: 0.0}
  - {id: L13, x: 21.6, y: -8.4, yaw: 0.0}
  - {id: L14, x: 21.6, y: -10.8, yaw: 0.0}
  # south corridor, east branch of the T-junction
  - {id: L15, x: 22.8, y: -12.0, yaw: 1.5707963}
  - {id: L16, x: 25.2, y: -12.0, yaw: 1.5707963}
  - {id: L17, x: 27.6, y: -12.0, yaw: 1.5707963}
  # south corridor, west branch
  - {id: L18, x: 20.4, y: -12.0, yaw: 1.5707963}
  - {id: L19, x: 18.0, y: -12.0, yaw: 1.5707963}
  - {id: L20, x: 15.6, y: -12.0, yaw: 1.5707963}
  # robotics laboratory (larger panels)
  - {id: L21, x: 12.0, y: -3.6, yaw: 0.0, length: 1.20, width: 0.60}
  - {id: L22, x: 12.0, y: -6.0, yaw: 0.0, length: 1.20, width: 0.60}

nodes:
  - {id: home, type: end_corridor, x: 0.0, y: 0.0, yaw: 0.0, description: "charging station"}
  - {id: lab_junction, type: corridor, x: 12.0, y: 0.0}
  - {id: lab_door, type: door, x: 12.0, y: -1.2, yaw: -1.5707963}
  - {id: robotics_lab, type: room, x: 12.0, y: -6.0, yaw: -1.5707963, description: "robotics laboratory"}
  - {id: corner, type: corner, x: 21.6, y: 0.0}
  - {id: storage_junction, type: corridor, x: 21.6, y: -6.0}
  - {id: storage_door, type: door, x: 22.8, y: -6.0, yaw: 0.0}
  - {id: t_junction, type: t_junction, x: 21.6, y: -12.0}
  - {id: office_door, type: door, x: 28.8, y: -12.0, yaw: 0.0}
  - {id: west_end, type: end_corridor, x: 14.4, y: -12.0, yaw: 3.1415927}

edges:
  - {from: home, to: lab_junction, lamps: [L01, L02, L03, L04, L05]}
  - {from: lab_junction, to: corner, lamps: [L06, L07, L08, L09]}
  - {from: lab_junction, to: lab_door}
  - {from: lab_door, to: robotics_lab, lamps: [L21, L22]}
  - {from: corner, to: storage_junction, lamps: [L10, L11, L12]}
  - {from: storage_junction, to: storage_door}
  - {from: storage_junction, to: t_junction, lamps: [L12, L13, L14]}
  - {from: t_junction, to: office_door, lamps: [L15, L16, L17]}
  - {from: t_junction, to: west_end, lamps: [L18, L19, L20]}
