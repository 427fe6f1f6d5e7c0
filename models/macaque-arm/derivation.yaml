# How models/macaque-arm/macaque-arm.osim and the body neuromuscular_common/bodies/macaque-arm.yaml
# are made from the limblab model (P ch. 2). Read by neuromuscular_bringup.macaque_arm;
# regenerate with   .venv/bin/python -m neuromuscular_bringup.macaque_arm   (see models/macaque-arm/README.md).
name: macaque-arm
source_model: limblab-monkey-arm/monkeyArm_current.osim
model_file: macaque-arm/macaque-arm.osim
paths: macaque-arm
curve_set: millard2012
description: >-
  the seed's macaque right arm (P ch. 2): the limblab model scaled to P's segment lengths and
  masses (P ch. 2), P Table A.1 joint limits, P Table 2.5's F_max, l_opt and pennation for its
  21 MTUs with tendon slack lengths fitted to the reach workspace, the model's parameters for
  the other 18 (Millard 2012 curves)

# Segments (P ch. 2, P Tables 2.2-2.3). length_m: the seed's length; measure: how the same length
# is measured on the unscaled model; bodies: the bodies scaled (uniformly) by
# factor = length_m / measured length. Massless helper frames go with their segment.
#   joint_centres [A, B]: distance between the centres of joints A and B at the default pose
#   mesh_extent body: extent of the body's bone mesh (Geometry/*.vtp) along the body's y axis
#     (the long axis), for a bone that carries no distal joint (ulna: olecranon tip to styloid;
#     hand: wrist centre to the tip of the longest finger)
# mass_body: the body that gets the segment's mass_kg (P ch. 2) and inertia; com_fraction: centre of mass at this fraction of length_m from the body
# origin (the proximal joint centre) along the body's -y axis (P Table 2.4, garbled; our
# reading); inertia: P 2.1-2.2 cylinder of this mass and length, radius from tissue density.
segments:
  humerus:
    length_m: 0.105
    measure: {joint_centres: [shoulder, elbow]}
    bodies: [humerus]
    mass_body: humerus
    mass_kg: 0.217
    com_fraction: 0.51
  ulna:
    length_m: 0.119
    measure: {mesh_extent: ulna}
    bodies: [ulna1, ulna]
    mass_body: ulna
    mass_kg: 0.120
    com_fraction: 0.43
  radius:
    length_m: 0.108
    measure: {joint_centres: [ulnar_radial, wrist]}
    bodies: [radius_jcc, radius, radius1]
    mass_body: radius
    mass_kg: 0.029
    com_fraction: 0.43
  hand:
    length_m: 0.064
    measure: {mesh_extent: hand}
    bodies: [hand]
    mass_body: hand
    mass_kg: 0.063
    com_fraction: 0.38
# Fixed bodies with the seed's masses and zero inertia (P ch. 2); not scaled (the seed gives no
# lengths for them), so the shoulder and the thorax/scapula attachments stay where they are.
fixed_bodies:
  clavicle: 0.017
  scapula: 0.074
# Segment cylinder radius r (P 2.1-2.2 leave it open): the radius of a solid cylinder of the
# segment's mass and length at soft-tissue density, r = sqrt(m / (rho pi l)).
tissue_density_kg_m3: 1050.0

# P Table A.1 (P ch. 2), degrees, replacing the .osim ranges.
joint_limits_deg:
  shoulder_adduction: [-100, 90]
  shoulder_rotation: [-20, 40]
  shoulder_flexion: [-75, 90]
  elbow_flexion: [20, 140]
  radial_pronation: [-90, 90]
  wrist_flexion: [-75, 90]
  wrist_abduction: [-60, 45]

# P Table 2.5 (P ch. 2): l_opt cm, l_s cm, pennation deg, F_max N, with the model's muscle names.
# Muscles split into several MTUs in the model share the seed's muscle: lat_dorsi_{sup,cen,inf}
# (latissimus dorsi) and pectoralis_{sup,inf} (pectoralis major) each take the seed's l_opt,
# l_s and pennation and F_max / (number of parts), so that the muscle's total force is the seed's.
# tricep_sho, the model's short head, is taken as the seed's tricep medial (P ch. 2).
table_2_5:
  bicep_lh:             {l_opt_cm: 4.6,  l_s_cm: 7.9, pennation_deg: 11, f_max_n: 129}
  bicep_sh:             {l_opt_cm: 6.5,  l_s_cm: 5.3, pennation_deg: 0,  f_max_n: 39}
  brachialis:           {l_opt_cm: 4.4,  l_s_cm: 2.1, pennation_deg: 0,  f_max_n: 66}
  brachioradialis:      {l_opt_cm: 8.5,  l_s_cm: 2.8, pennation_deg: 0,  f_max_n: 54}
  coracobrachialis:     {l_opt_cm: 1.1,  l_s_cm: 3.6, pennation_deg: 13, f_max_n: 48}
  deltoid_ant:          {l_opt_cm: 5.1,  l_s_cm: 0.1, pennation_deg: 0,  f_max_n: 45}
  deltoid_med:          {l_opt_cm: 2.6,  l_s_cm: 1.9, pennation_deg: 22, f_max_n: 114}
  deltoid_pos:          {l_opt_cm: 4.4,  l_s_cm: 1.3, pennation_deg: 0,  f_max_n: 33}
  dorsoepitrochlearis:  {l_opt_cm: 5.5,  l_s_cm: 3.0, pennation_deg: 0,  f_max_n: 39}
  ext_carp_rad_brevis:  {l_opt_cm: 2.7,  l_s_cm: 10,  pennation_deg: 12, f_max_n: 72}
  ext_carpi_rad_longus: {l_opt_cm: 4.7,  l_s_cm: 7.9, pennation_deg: 0,  f_max_n: 123}
  infraspinatus:        {l_opt_cm: 2.4,  l_s_cm: 4.6, pennation_deg: 8,  f_max_n: 183}
  lat_dorsi_sup:        {l_opt_cm: 10.6, l_s_cm: 7.8, pennation_deg: 0,  f_max_n: 126, parts: 3}
  lat_dorsi_cen:        {l_opt_cm: 10.6, l_s_cm: 7.8, pennation_deg: 0,  f_max_n: 126, parts: 3}
  lat_dorsi_inf:        {l_opt_cm: 10.6, l_s_cm: 7.8, pennation_deg: 0,  f_max_n: 126, parts: 3}
  pectoralis_sup:       {l_opt_cm: 6.8,  l_s_cm: 0.8, pennation_deg: 0,  f_max_n: 159, parts: 2}
  pectoralis_inf:       {l_opt_cm: 6.8,  l_s_cm: 0.8, pennation_deg: 0,  f_max_n: 159, parts: 2}
  subscapularis:        {l_opt_cm: 1.8,  l_s_cm: 2.9, pennation_deg: 24, f_max_n: 384}
  supraspinatus:        {l_opt_cm: 2.9,  l_s_cm: 3.6, pennation_deg: 8,  f_max_n: 111}
  teres_major:          {l_opt_cm: 4.5,  l_s_cm: 3.3, pennation_deg: 16, f_max_n: 93}
  teres_minor:          {l_opt_cm: 1.3,  l_s_cm: 1.4, pennation_deg: 10, f_max_n: 54}
  tricep_lat:           {l_opt_cm: 3.6,  l_s_cm: 7.0, pennation_deg: 27, f_max_n: 213}
  tricep_lon:           {l_opt_cm: 3.9,  l_s_cm: 6.6, pennation_deg: 29, f_max_n: 243}
  tricep_sho:           {l_opt_cm: 3.9,  l_s_cm: 2.9, pennation_deg: 26, f_max_n: 99}

# P ch. 3 / P Table 3.3 rows the names do not give (afferent_mapper.segments.row_for_muscle
# gives the rest: bicep_* → biceps, tricep_* → triceps, deltoid_* → deltoid (= biceps' row),
# the forearm muscles named in Table 3.3 → their row; every other muscle → null, no row).
spinal_rows:
  ext_carpi_rad_longus: ext_carpi_radialis
  ext_carp_rad_brevis: ext_carpi_radialis

# The reach workspace: the box around the poses the built-in muscle scenarios reach
# (arm-excitation's centre-out reach, P Fig. 2.12-2.13: shoulder and elbow flexion, with the
# shoulder rotation, adduction and wrist play the open-loop reach brings; arm-stretch-reflex's
# elbow 60-90 deg), measured in process, within the seed's Table A.1 limits, rad.
# Tendon slack lengths are fitted over it; the body's tests check l̃M in [0.6, 1.4] on it.
reach_workspace:
  shoulder_adduction: [-0.2, 0.55]
  shoulder_rotation: [-0.1, 0.69]
  shoulder_flexion: [-0.2, 0.6]
  elbow_flexion: [1.0, 2.35]
  radial_pronation: [-0.35, 0.1]
  wrist_flexion: [-0.3, 0.1]
  wrist_abduction: [-0.25, 0.6]
# Normalized fibre-length operating range to keep (P ch. 4 footnote), and the activations at
# which the elastic-tendon equilibrium is checked.
operating_range: [0.6, 1.4]
check_activations: [0.01, 0.5, 1.0]
workspace_samples: 2000
workspace_seed: 7
