name: Replay of the connection-to-drilling surface log
description: >
  The horizontal well of configs/programs/connection_to_drilling.yaml driven by a
  surface log instead of a program: connection_surface_log.csv, the surface channels of
  that program's run every 0.5 s (written by scripts/run_programs.py replay with
  drillsim.replay.write_surface_log): time, quill speed set point, block height, flow,
  WOB set point and mode, and the hookload and surface torque as the recordings the
  replay is compared with (/field/..., the residuals in drillsim summary).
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
  mode: rotating_off_bottom   # where the log has no mode column
  bit_depth: 2869.7
  flow_rate: 0
  replay: {file: connection_surface_log.csv, max_gap: 60}
simulation:
  segment_length: 30
  output: {interval: 0.05}
