name: Volve 15/9-F-9 A (friction tuning on the USROP drilling log)
description: >
  Plan for fitting friction to the on-bottom drilling log of Volve well 15/9-F-9 A
  (491-1206 m MD). The data are not in this repository: the survey is read from the
  shared field-data folder beside the clone (../../shared/fielddata/, see
  fielddata/README.md); point trajectory.survey_file elsewhere with
  --set trajectory.survey_file=/path/volve_F9A_survey.csv.
  Wellbore from the 2016 wellbore-geometry record: riser 0-139 m (ID 0.3124 m), 13 3/8 in
  casing 139-397 m (ID 0.31496 m), 9 5/8 in casing 397-941 m (ID 0.216789 m), open 8 1/2 in
  hole 941-1206 m (the record's 0.168 m "as logged" is smaller than the 8 1/2 in bit that
  drilled it; the bit size is used). While the 12 1/4 in section (491-~941 m) was drilled the
  9 5/8 in casing was not yet set, so the cased/open split is only right for the 8 1/2 in
  section: fit one friction factor (--mu-cased same); the soft-string model does not use
  the hole diameter. String: 5.5 in drill pipe (OD 0.1397 m, ID 0.123825 m, the 2016 tubular
  record), 25.8 kg/m steel body + 10 % for tool joints = 28.4 kg/m, 7 in tool joints. The BHA
  used is not known: an assumed 8 1/2 in-section BHA of 5.5 in HWDP (140 m, 85 kg/m) and
  6 3/4 in collars (60 m, 150 kg/m). Mud 1210 kg/m3, the median of the log (1.19-1.23 SG).
  Contains data from the Volve data village, made available by Equinor and the Volve licence
  partners; drilling data via the USROP data set (Tunkiel et al.).
trajectory:
  survey_file: ../../shared/fielddata/volve_F9A_survey.csv
wellbore:
  - {type: cased, bottom_md: 139, inner_diameter: 0.31242}
  - {type: cased, bottom_md: 397, inner_diameter: 0.31496}
  - {type: cased, bottom_md: 941, inner_diameter: 0.216789}
  - {type: open, bottom_md: 1206, diameter: "8.5 in"}
fluid: {density: 1210, viscosity: "20 cP"}
string:
  - {type: drill_pipe, length: 1005.7, od: 0.1397, id: 0.123825, linear_mass: 28.4, tool_joint_od: "7 in"}
  - {type: hwdp, length: 140, od: 0.1397, id: 0.0825, linear_mass: 85}
  - {type: collar, length: 60, od: "6.75 in", id: "2.8125 in", linear_mass: 150}
  - {type: bit, diameter: "8.5 in"}
bit_rock: {model: yigit}
operation:
  mode: drilling
  surface_rpm: 140
simulation:
  segment_length: 30
