# The built-in reach of `arm26-excitation` (case 1), written to arm26-reach.sto by
# tools/excitations/reach_pattern.py; a test keeps the two equal. The same triphasic
# shoulder-and-elbow flexion as centre-out-reach.yaml (see there for the shape's source) on
# OpenSim's arm26 muscles: the biceps heads (shoulder and elbow flexors) and brachialis are
# the agonists, the triceps heads the antagonists.
body: arm26
sample_rate: 100.0
duration: 1.0
background: 0.02
groups:
  agonist: [BIClong, BICshort, BRA]
  antagonist: [TRIlong, TRIlat, TRImed]
phases:
  - {group: agonist, kind: burst, start: 0.10, end: 0.22, peak: 0.40}
  - {group: antagonist, kind: burst, start: 0.19, end: 0.31, peak: 0.25}
  - {group: agonist, kind: burst, start: 0.29, end: 0.39, peak: 0.15}
  - {group: agonist, kind: hold, start: 0.30, rise: 0.08, level: 0.10}
