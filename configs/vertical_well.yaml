name: Short vertical well
description: >
  A 1500 m vertical well in 8-1/2 in hole with 5 in drill pipe and 6-1/2 in collars:
  the simplest geometry (no wall contact in the soft-string model), for checks against
  hand calculations of hookload and natural frequencies.
trajectory:
  survey: {md: [0, 1500], inclination: [0, 0], azimuth: [0, 0]}
wellbore:
  - {type: cased, bottom_md: 800, inner_diameter: "8.835 in"}
  - {type: open, bottom_md: 1500, diameter: "8.5 in"}
fluid: {density: 1100}
string:
  - {type: drill_pipe, length: 1349.7, od: "5 in", id: "4.276 in", linear_mass: "21.9 lb/ft", tool_joint_od: "6.625 in"}
  - {type: collar, length: 150, od: "6.5 in", id: "2.8125 in"}
  - {type: bit, diameter: "8.5 in"}
operation:
  mode: rotating_off_bottom
  surface_rpm: 80
simulation:
  duration: 10
