name: Drill-off test, rotary PDC, horizontal well
description: >
  A drill-off test on the rotary horizontal well (configs/horizontal_well_rotary.yaml:
  no mud motor) with a PDC (drag) bit, the depth-of-cut law of Detournay & Defourny
  (bit_rock.model detournay, its illustrative defaults): the autodriller holds the
  surface WOB at 20, 40, ... 140 kN, 60 s each, at 120 rpm. Each phase's second half
  gives the ROP, the bit torque and speed at that WOB (drillsim summary RUN.h5 --phase
  wob_60), hence ROP against WOB, the mechanical specific energy and the founder
  point: scripts/run_programs.py drill_off and docs/studies/programs.md.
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
  - {type: drill_pipe, length: 1743.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: collar, name: MWD / NMDC, length: 18, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: collar, name: near-bit collar, length: 8, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: bit, diameter: "8.75 in"}
bit_rock: {model: detournay}
operation:
  flow_rate: "400 gpm"
  program:
    - {name: wob_20, mode: drilling, duration: 60, surface_rpm: 120, wob_setpoint: "20 kN"}
    - {name: wob_40, duration: 60, wob_setpoint: "40 kN"}
    - {name: wob_60, duration: 60, wob_setpoint: "60 kN"}
    - {name: wob_80, duration: 60, wob_setpoint: "80 kN"}
    - {name: wob_100, duration: 60, wob_setpoint: "100 kN"}
    - {name: wob_120, duration: 60, wob_setpoint: "120 kN"}
    - {name: wob_140, duration: 60, wob_setpoint: "140 kN"}
simulation:
  segment_length: 30
  output: {interval: 0.05}
