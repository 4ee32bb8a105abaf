# yaml-language-server: $schema=../bench/schemas/scenario.schema.json
#
# The paper's validation (Wang, Xu et al. 2019, section 2, Figs. 3-5). Proves two things:
# 1. over one full 24 s period of the eq. 4 trajectory (speed 1, one repetition) the joint angles
#    computed by IK from the measured handle position differ from the patient's measured joint
#    angles by no more than 1 deg (the bench's bar; the paper's headline result, Fig. 5, is 3 deg);
# 2. the paper's jtraj case, qa = [0 0 pi/2 pi/7 pi/6 0] to qb = [0 0 pi/2 pi/8 0 0] over
#    t = 0:0.1:2, is a quintic with exact end points and zero boundary velocity and acceleration;
#    its last three joints (shoulder, elbow, wrist) give the handle path of Fig. 3.
name: paper_validation
description: >-
  The paper's Fig. 5 result on the bench: over one 24 s eq. 4 period, IK of the measured handle
  pose matches the measured joint angles within 1 deg (the paper: 3 deg); and the paper's jtraj qa->qb case.
seed: 0
steps:
  - setup: {}
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}
  - wait: {until: "cycles >= 1", timeout_s: 30}
  - wait: {until: ready, timeout_s: 5}
checks:
  - ik_consistency: {max_deg: 1.0}  # the bench's bar; the paper reports at most 3 deg
  - tracking: {}
  - period: {expected_s: 24}
  - cycle_count: {expected: 1}
  - range_of_motion: {}
  - jtraj_case:
      # degrees of the paper's radians: pi/2 = 90, pi/7 = 25.714..., pi/6 = 30, pi/8 = 22.5
      qa_deg: [0, 0, 90, 25.714285714285715, 30, 0]
      qb_deg: [0, 0, 90, 22.5, 0, 0]
      duration_s: 2.0
      step_s: 0.1
      arm_joints: [3, 4, 5]
      tol_deg: 1.0e-9
