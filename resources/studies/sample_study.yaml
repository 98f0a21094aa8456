# A Palpate study definition (docs/method.md "Study protocol", paper IV). Paths are relative to this
# file. Validate and create its store:  palpate study new resources/studies/sample_study.yaml
# Dry run with synthetic data:          palpate study run resources/studies/sample_study.yaml \
#                                         --backend fake --participant scripted:policy
# One participant only: add --only P01. On a real arm: --backend external (docs/external_runner.md)
palpate_study: 1                 # file format version
title: "Pilot: tactile saliency vs human baseline on the bundled YCB objects"
seed: 20260101                   # every pose, pool, control set and scripted pick derives from it
pilot: true                      # rehearsal: left out of analyses unless --include-pilot
backend: sim                     # sim = the simulated robot; a real arm: run and resume with
                                 # --backend external and a lab's runner (docs/external_runner.md)
# hand: ../hands/robotiq_hand_e.json   # hand geometry file; omitted = the built-in Hand-E
trials_per_object: 2             # the paper: 2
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
  - {name: master_chef_can, abbreviation: mcc, mesh: ../samples/objects/ycb/002_master_chef_can.ply, capture: sim}
  - {name: cracker_box, abbreviation: box, mesh: ../samples/objects/ycb/003_cracker_box.ply, capture: sim}
  - {name: tomato_soup_can, abbreviation: tsc, mesh: ../samples/objects/ycb/005_tomato_soup_can.ply, capture: sim}
  - {name: mustard_bottle, abbreviation: mb, mesh: ../samples/objects/ycb/006_mustard_bottle.ply, capture: sim}
  - {name: tuna_fish_can, abbreviation: tfc, mesh: ../samples/objects/ycb/007_tuna_fish_can.ply, capture: sim}
  - {name: apple, abbreviation: ap, mesh: ../samples/objects/ycb/013_apple.ply, capture: sim}
  - {name: bleach_cleanser, abbreviation: bc, mesh: ../samples/objects/ycb/021_bleach_cleanser.ply, capture: sim}
  - {name: mug, abbreviation: mug, mesh: ../samples/objects/ycb/025_mug.ply, capture: sim}
  - {name: mini_soccer_ball, abbreviation: sb, mesh: ../samples/objects/ycb/053_mini_soccer_ball.ply, capture: sim}
  - {name: tennis_ball, abbreviation: tb, mesh: ../samples/objects/ycb/056_tennis_ball.ply, capture: sim}
  - {name: foam_brick, abbreviation: fb, mesh: ../samples/objects/ycb/061_foam_brick.ply, capture: sim}
  - {name: cups, abbreviation: cup, mesh: ../samples/objects/ycb/065-a_cups.ply, capture: sim}
participants:                    # pseudonymous ids only
  - id: P01
  - id: P02
