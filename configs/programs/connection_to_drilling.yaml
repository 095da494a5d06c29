name: Connection to drilling, horizontal well with mud motor and agitator
description: >
  The sequence after a connection on the horizontal well of configs/horizontal_well.yaml
  (agitator 250 m behind the bit, mud motor, PDC bit on the Yigit law): the string
  hangs 0.3 m off bottom, pumps off; the pumps come on (the motor turns the bit, the
  agitator starts); the top drive rotates the string up to 60 rpm; then drilling: the
  autodriller lowers the block at its feed limit until the bit tags bottom, and holds
  60 kN of surface WOB. Each phase is selected by name (drillsim summary RUN.h5
  --phase drill). docs/studies/programs.md shows the run.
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
  bit_depth: 2869.7        # 0.3 m off bottom
  program:
    - {name: connection, mode: rotating_off_bottom, duration: 5, surface_rpm: 0, flow_rate: 0}
    - {name: pumps_on, duration: 10, flow_rate: "400 gpm"}
    - {name: rotate, duration: 15, surface_rpm: 60, ramp_time: 5}
    - {name: drill, mode: drilling, duration: 60, wob_setpoint: "60 kN"}
simulation:
  segment_length: 30
  output: {interval: 0.05}
