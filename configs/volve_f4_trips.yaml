name: Volve 15/9-F-4 (friction from the 2016 tubing and drill-pipe trips)
description: >
  Plan for fitting the cased-hole friction factor to the four clean trips of the Volve
  15/9-F-4 rig time log of October 2016 (plug and abandonment: 7 in tubing pulled, then
  5 1/2 in drill pipe run on top of the remaining tubing and pulled again). The data are
  not in this repository: the survey is read from the shared field-data folder beside the
  clone (../../shared/fielddata/, see fielddata/README.md); the time log is
  volve_F4_rig_time_2016.csv in the same folder.
  Wellbore from the 2016 wellbore-geometry record (4VIRG33): riser 0-20 m (ID 508 mm),
  casing 20-593 m (ID 245.36 mm), 9 5/8 in casing 593-2630 m (ID 216.79 mm), then open
  hole to 3510 m (logged as 177.8 mm, taken here as 8 1/2 in; no trip reaches it).
  Fluid: seawater (bullheaded into the well on 2 October; density not logged), 1025 kg/m3.
  From 5 October 05:00 fresh cement sits around the lower tubing (top of cement 2438 m):
  the trips after it see other buoyancy and drag than this plan says.
  Tubulars (S1 tubular records give OD, ID and length only, no weight): 7 in tubing OD
  177.80 mm, ID 157.48 mm, taken as 29 lb/ft nominal = 43.2 kg/m with couplings (assumed;
  7.68 in coupling OD assumed); 5 1/2 in drill pipe OD 139.70 mm, ID 121.36 mm, 21.9 lb/ft
  body, taken as 36.0 kg/m with tool joints (assumed; 7 in joints). The linear masses are
  not known: tune-friction fits one mass scale for the whole string with the friction.
  The lower end of the pipe (no bit) is a short 'bit' of the tubing's OD; the spear that
  held the tubing is not described (sizes unknown).
  The string at each sample (string_changes): the plan's string (7 in tubing only; its
  length follows the bit depth) until the tubing is held by the spear; from 5 Oct 00:15
  (run 15/9-F-4-3) 2054 m of tubing with drill pipe above it; from 6 Oct 00:50 (spear
  released, the tubing left on the cement) drill pipe and the spear only.
  Contains data from the Volve data village, made available by Equinor and the Volve
  licence partners.
trajectory:
  survey_file: ../../shared/fielddata/volve_F4_survey.csv
wellbore:
  - {type: cased, bottom_md: 20, inner_diameter: 0.508}
  - {type: cased, bottom_md: 593, inner_diameter: 0.24536}
  - {type: cased, bottom_md: 2630, inner_diameter: 0.21679}
  - {type: open, bottom_md: 3510, diameter: "8.5 in"}
fluid: {density: 1025, viscosity: "1 cP"}
string:
  - {type: drill_pipe, name: 7 in tubing, length: 2573.6, od: 0.1778, id: 0.15748, linear_mass: 43.2, tool_joint_od: 0.1951}
  - {type: bit, name: lower end of the tubing (no bit), diameter: 0.1778, length: 0.3, mass: 15}
string_changes:
  - from_time: "2016-10-05T00:15:00Z"
    description: run 15/9-F-4-3, 5 1/2 in drill pipe on top of 2054 m of 7 in tubing held by the spear
    string:
      - {type: drill_pipe, name: 5 1/2 in drill pipe, length: 562, od: 0.1397, id: 0.12136, linear_mass: 36.0, tool_joint_od: 0.1778}
      - {type: drill_pipe, name: 7 in tubing, length: 2053.7, od: 0.1778, id: 0.15748, linear_mass: 43.2, tool_joint_od: 0.1951}
      - {type: bit, name: lower end of the tubing (no bit), diameter: 0.1778, length: 0.3, mass: 15}
  - from_time: "2016-10-06T00:50:00Z"
    description: spear released, the tubing stays on the cement; drill pipe and the spear come out
    string:
      - {type: drill_pipe, name: 5 1/2 in drill pipe, length: 364, od: 0.1397, id: 0.12136, linear_mass: 36.0, tool_joint_od: 0.1778}
      - {type: bit, name: spear (size not recorded), diameter: 0.15, length: 1.0, mass: 300}
operation:
  mode: pick_up
  trip_speed: 0.3
  bit_depth: 2573.9
  surface_rpm: 0
  flow_rate: 0
simulation:
  segment_length: 30
