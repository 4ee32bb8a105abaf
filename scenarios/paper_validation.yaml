# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# The paper's validation (Wang, Xu et al. 2019, section 2, Figs. 3-5), on the realistic patient.
# Proves two things:
# 1. over one full 24 s period of the eq. 4 trajectory (speed 1, one repetition) the joint angles
#    computed by IK from the measured handle pose, with the chain the therapist entered, differ
#    from the true patient's joint angles by at most 3 deg (the paper's Fig. 5 anchor). The
#    reference gives 2.47 deg (elbow, t=15.7 s; `bench run scenarios/paper_validation.yaml`, the
#    ik_consistency value in report.json). What produces it, with the patient file's realistic
#    model (bench.plant.person): the glenohumeral centre follows the shoulder rhythm as the arm
#    rises and falls (de Groot & Brand's clavicle regressions, at the passive_fraction a relaxed
#    arm shows), up to about 5 mm from where the entered abdomen_to_shoulder puts it, and the
#    girdle gives a little to the handle's pull: about 1.5 deg of the elbow's error; the hand
#    slides up to about 1.7 mm on the grip under the arm's weight (grip compliance): about 1 deg.
#    With a rigid patient (the chain itself, glued to the grip) the same figure is 0.0015 deg.
#    The joints stay far inside their anatomical ranges (overstretch, passive_moment).
# 2. the paper's jtraj case, qa = [0 0 pi/2 pi/7 pi/6 0] to qb = [0 0 pi/2 pi/8 0 0] over
#    t = 0:0.1:2, is a quintic with exact end points and zero boundary velocity and acceleration;
#    its last three joints (shoulder, elbow, wrist) give the handle path of Fig. 3.
name: paper_validation
description: >-
  The paper's Fig. 5 result on the bench with the realistic patient (moving shoulder centre, hand
  compliant on the grip): over one 24 s eq. 4 period, IK of the measured handle pose matches the
  true patient's joint angles within the paper's 3 deg; and the paper's jtraj qa->qb case.
seed: 0
patient_model: realistic
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  - wait: {until: "cycles >= 1", timeout_s: 30}
  - wait: {until: ready, timeout_s: 5}
checks:
  - ik_consistency: {max_deg: 3.0}  # the paper: at most 3 deg; the reference: 2.47 deg
  - tracking: {}
  - period: {expected_s: 24}
  - cycle_count: {expected: 1}
  - range_of_motion: {}
  - overstretch: {}
  - passive_moment: {}
  - jtraj_case:
      # degrees of the paper's radians: pi/2 = 90, pi/7 = 25.714..., pi/6 = 30, pi/8 = 22.5
      qa_deg: [0, 0, 90, 25.714285714285715, 30, 0]
      qb_deg: [0, 0, 90, 22.5, 0, 0]
      duration_s: 2.0
      step_s: 0.1
      arm_joints: [3, 4, 5]
      tol_deg: 1.0e-9
