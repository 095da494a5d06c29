name: Build-and-hold deviated well
description: >
  J-type deviated well: vertical to 600 m, a 3 deg/30 m build to 45 deg towards N30E, a
  1 deg/30 m turn to N45E on the tangent, then a 45 deg hold, in 12-1/4 in hole below
  13-3/8 in casing set at 600 m. 5 in drill pipe, HWDP, 8 in collars and a stabiliser.
trajectory:
  sections:
    - {vertical: 600}
    - {build: {rate: "3 deg/30m", to_inclination: 45, azimuth: 30}}
    - {turn: {rate: "1 deg/30m", to_azimuth: 45}}
    - {hold: 1000}
wellbore:
  - {type: cased, bottom_md: 600, inner_diameter: "12.415 in", friction: {static: 0.25, kinetic: 0.20}}
  - {type: open, bottom_md: 2400, diameter: "12.25 in", friction: {static: 0.33, kinetic: 0.28}}
fluid: {density: "10.5 ppg", viscosity: "25 cP"}
string:
  - {type: drill_pipe, length: 2148.7, od: "5 in", id: "4.276 in", linear_mass: "21.9 lb/ft", tool_joint_od: "6.625 in"}
  - {type: hwdp, length: 150, od: "5 in", id: "3 in", linear_mass: "49.3 lb/ft"}
  - {type: collar, length: 90, od: "8 in", id: "2.8125 in"}
  - {type: stabilizer, length: 2, od: "8 in", id: "2.8125 in", blade_diameter: "12.25 in"}
  - {type: collar, length: 9, od: "8 in", id: "2.8125 in"}
  - {type: bit, diameter: "12.25 in"}
operation:
  mode: rotating_off_bottom
  surface_rpm: 100
simulation:
  duration: 10
