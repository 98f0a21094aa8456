# One object of the sample study (resources/studies/sample_study.yaml), for measuring the subject
# view on a simulated capture (docs/subject_view.md "How it is measured").
# A Palpate study definition (docs/method.md "Study protocol", paper IV). Paths are relative to this
# file. Validate and create its store:  palpate study new resources/studies/sample_study.yaml
# Dry run with synthetic data:          palpate study run resources/studies/sample_study.yaml \
#                                         --backend fake --participant scripted:policy
palpate_study: 1                 # file format version
title: "Subject view check: the simulated tomato soup can alone"
seed: 20260101                   # every pose, pool, control set and scripted pick derives from it
pilot: true                      # rehearsal: left out of analyses unless --include-pilot
backend: sim                     # sim | real
# hand: ../hands/robotiq_hand_e.json   # hand geometry file; omitted = the built-in Hand-E
trials_per_object: 1             # the paper: 2
pose_randomization:              # object placed in a seeded random pose each trial
  table_centre_m: [0.0, -0.45, 0.0]
  x_range_m: 0.05
  y_range_m: 0.05
  yaw_range_deg: 180
counterbalance: balanced_latin_square   # object order across participants (none | balanced_latin_square)
conditions: [algorithm, random, top_ranked]   # the paper's algorithm and two chance-level controls
backend_params:
  fake_latency_ms: 0             # only read by --backend fake
  fake_fault_rate: 0.05
method:                          # the method's parameters, passed to the backend and stored as is
  saliency:
    normal_k: 50
    smoothness_angle_rad: 0.06
    supervoxel_resolution_m: 0.005
    seed_resolution_m: 0.01
  pool:
    samples: 500
    orientations: 8
  selection:
    n_per_pose: 3
    # Departs from the paper for feasibility: n_a runs to ~180 on these objects, more than a person
    # can pick with care. At most 20 grasps are kept (more votes, then smaller phi, distance, id);
    # the paper study (paper_study.yaml) has no cap.
    max_grasps: 20
objects:                         # name (exports), abbreviation (Table I column), mesh, capture
  - {name: tomato_soup_can, abbreviation: tsc, mesh: ../../resources/samples/objects/ycb/005_tomato_soup_can.ply, capture: sim}
participants:                    # pseudonymous ids only
  - id: P01
  - id: P02

