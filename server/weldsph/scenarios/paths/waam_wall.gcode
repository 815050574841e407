(weldsph: three-layer WAAM wall, 30 mm long, on a 4 mm plate)
(coordinates: wire-tip position in scene mm; M3/M5 switch the arc, as on a CNC-based WAAM rig)
G21 G90 G17
G0 X5 Y0 Z9
M3
G1 X35 F360         (layer 1, 6 mm/s)
M5
G4 P2               (interpass cooling, arc off)
G0 Z10.5
M3
G1 X5               (layer 2, back the other way)
M5
G4 P2
G0 Z12
M3
G1 X35              (layer 3)
M5
G0 Z20
M30
