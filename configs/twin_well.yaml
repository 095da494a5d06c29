name: Synthetic twin horizontal well (friction tuning)
description: >
  The plan behind the synthetic twin data in fielddata/ (scripts/make_synthetic_twin.py).
  The MODEL.md section 9 horizontal well (vertical to a KOP at 1100 m, 10 deg/30 m build
  to 90 deg at 1370 m MD, lateral to 2870 m MD, 4-1/2 in drill pipe, HWDP above the KOP)
  with 9-5/8 in intermediate casing set at 1500 m, through the build and 130 m into the
  lateral, so that the cased friction acts on wall contact and can be told apart from the
  open-hole friction. Known truth: kinetic friction 0.18 cased and 0.28 open, block
  weight 300 kN. No agitator or mud motor: the twin is a plain tripping string.
trajectory:
  sections:
    - {vertical: 1100}
    - {build: {rate: "10 deg/30m", to_inclination: 90}}
    - {hold: 1500}
wellbore:
  - {type: cased, bottom_md: 1500, inner_diameter: "8.835 in", friction: {static: 0.216, kinetic: 0.18}}
  - {type: open, bottom_md: 2870, diameter: "8.75 in", friction: {static: 0.336, kinetic: 0.28}}
fluid: {density: "9.6 ppg", viscosity: "20 cP"}
string:
  - {type: drill_pipe, length: 820, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: hwdp, length: 280, od: "4.5 in", id: 0.0714, linear_mass: 62.5}
  - {type: drill_pipe, length: 1743.7, od: "4.5 in", id: 0.09718, linear_mass: 27.4, tool_joint_od: "6.25 in"}
  - {type: collar, name: MWD / NMDC and collars, length: 26, od: "6.75 in", id: 0.0714, linear_mass: 150}
  - {type: bit, diameter: "8.75 in"}
rig: {block_weight: "300 kN"}
bit_rock: {model: yigit}
top_drive: {model: prescribed}
operation:
  mode: pick_up
  surface_rpm: 0
  trip_speed: 0.1
simulation:
  duration: 40
  segment_length: 30
