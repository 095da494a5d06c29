name: Canadian-style horizontal well (MODEL.md section 9)
description: >
  Paper-like horizontal well after Sarker, Rideout & Butt (2017): vertical to a KOP at
  1100 m, a 10 deg/30 m build to 90 deg landing at 1370 m MD (1271.9 m TVD) and a
  1500 m lateral to 2870 m MD in 8-3/4 in hole. 4-1/2 in drill pipe, HWDP above the
  KOP, an agitator about 250 m behind the bit, a 6-3/4 in mud motor and a PDC bit.
  Every value is a documented engineering default ([DEF] in MODEL.md), not paper data.
trajectory:
  sections:
    - {vertical: 1100}
    - {build: {rate: "10 deg/30m", to_inclination: 90}}
    - {hold: 1500}
wellbore:
  - {type: cased, bottom_md: 1100, inner_diameter: "8.835 in", friction: {static: 0.24, kinetic: 0.20}}
  - {type: open, bottom_md: 2870, diameter: "8.75 in", friction: {static: 0.30, kinetic: 0.25}}
fluid: {density: "9.6 ppg", viscosity: "20 cP"}
string:
  - {type: drill_pipe, length: 820, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: hwdp, length: 280, od: "4.5 in", id: 0.0714, linear_mass: 62.5}
  - {type: drill_pipe, length: 1517.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: agitator, length: 6, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: drill_pipe, length: 220, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: collar, name: MWD / NMDC, length: 18, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: mud_motor, length: 8, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: bit, diameter: "8.75 in"}
bit_rock: {model: yigit}
operation:
  mode: rotating_off_bottom
  surface_rpm: 60
  flow_rate: "400 gpm"
simulation:
  duration: 20
  segment_length: 30
