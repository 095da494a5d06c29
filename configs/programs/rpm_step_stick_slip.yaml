name: Rpm step out of stick-slip, rotary horizontal well
description: >
  The rotary horizontal well of configs/horizontal_well_rotary.yaml (no mud motor,
  Yigit bit law, top-drive speed loop pi) drilling at 60 kN surface WOB: at 60 rpm the
  bit stick-slips (severity about 1.1 in docs/studies/stick_slip_map.md); the driller
  steps the top drive to 120 rpm over 5 s and the bit speed settles (severity about
  0.06 there). Compare the two phases with drillsim summary RUN.h5 --phase 1 and
  --phase 2; docs/studies/programs.md shows the run.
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
  - {type: collar, name: near-bit collar, length: 8, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: bit, diameter: "8.75 in"}
bit_rock: {model: yigit}
top_drive: {control: pi}
operation:
  flow_rate: "400 gpm"
  program:
    - {name: rpm_60, mode: drilling, duration: 45, surface_rpm: 60, wob_setpoint: "60 kN"}
    - {name: rpm_120, duration: 45, surface_rpm: 120, ramp_time: 5}
simulation:
  segment_length: 30
  output: {interval: 0.05}
