# yaml-language-server: $schema=../bench/schemas/requirements.schema.json
#
# What the trainer's controller firmware must do, one entry per requirement: the only home of
# these numbers. The bench's oracles judge a firmware by the frames it sends against these limits
# (never against the firmware's own constants); the reference controller reads them as its
# specification. `bench trace` prints which checks of the shipped suite verify each one.
#
# Fields: id, title, statement, quantity (what is measured), limit + unit (the bound the check
# applies; `kind` says how: max, min, equal, tolerance = +/- limit around `nominal`), source,
# and for limits set near the bench's own noise floor: `noise_floor` (what the reference
# controller gives, with the command that measures it) and `margin` (why the limit sits where it
# does). Times are from the event the statement names; "cycle" is the 5 ms control period.
#
# Sources: [paper] Wang, Xu et al., Chin. J. Med. Phys. 36(12):1466-1471, 2019 (eq. 4, Table 1,
# Fig. 5); [device] the reference machine's description (assets/device.yaml, DEVICE.md part B);
# [dbc] the protocol, assets/trainer.dbc; [iec] IEC 80601-2-78:2019 (rehabilitation robots:
# limit the range of motion and the interaction force, a safe stop the operator can trigger);
# [design] the bench's reference design, stated here so a firmware team can meet it.
name: crawl-trainer controller requirements
version: 1

requirements:
  # -- safety -------------------------------------------------------------------------------------
  - id: REQ-SAFE-001
    title: E-stop disables every drive
    statement: >-
      When the e-stop button is pressed, the controller commands DisableVoltage on all six servo
      drives and Disable on the tail stepper within the limit, and keeps commanding them so until
      RESET.
    quantity: time from the button press to the last of the seven disable commands
    kind: max
    limit: 30
    unit: ms
    source: "[iec] safe stop; [design] Safety_Status every 10 ms, seen in the next 5 ms cycle"
    noise_floor: "reference: 10-25 ms (setpoints every cycle, TailStepper_Command every 10 ms)"
    margin: >-
      one Safety_Status cycle (10 ms) + one control cycle (5 ms) + one TailStepper_Command
      cycle (10 ms) + one control cycle of slack
  - id: REQ-SAFE-002
    title: Immediate faults are reported and latched
    statement: >-
      After an e-stop, a drive fault or repeated end-to-end failures, Controller_State reports
      estop_latched (fault estop) or fault (drive_fault, e2e) within the limit of the event; the
      controller refuses RESET with reason estop_pressed while the button is still pressed, and
      accepts RESET into idle once it is released.
    quantity: time from the event to the first Controller_State with the state and fault code
    kind: max
    limit: 50
    unit: ms
    source: "[iec] safe stop; [dbc] Controller_State every 20 ms"
    margin: "20 ms to react + one Controller_State cycle (20 ms) + 10 ms"
  - id: REQ-SAFE-003
    title: The machine is still after an e-stop
    statement: The handles are still (slower than 2 mm/s) within the limit of the button press.
    quantity: time from the button press to both handles still
    kind: max
    limit: 100
    unit: ms
    source: "[iec] safe stop; [device] STO of the safety node and holding brakes"
    noise_floor: "reference: 67-70 ms (bench run scenarios/estop_during_motion.yaml)"
  - id: REQ-SAFE-004
    title: HMI heartbeat loss stops the session
    statement: >-
      When no HMI_Heartbeat arrives for 0.3 s, the controller starts a controlled stop (reports
      stopping) within the limit of the last heartbeat it received, stops along the crawl path
      (REQ-SAFE-010), and ends in fault hmi_heartbeat.
    quantity: time from the last HMI heartbeat to the first Controller_State in stopping or fault
    kind: max
    limit: 330
    unit: ms
    nominal: 300
    source: "[design] HMI heartbeat every 100 ms, three missed"
    margin: "0.3 s + one control cycle (5 ms) + one Controller_State cycle (20 ms) + 5 ms"
  - id: REQ-SAFE-005
    title: Node heartbeat loss stops the session
    statement: >-
      When a drive, the stepper, the setup actuators, a force sensor or the safety node sends no
      heartbeat for 0.3 s while the machine moves, the controller starts a controlled stop within
      the limit of that node's last heartbeat and ends in fault drive_heartbeat.
    quantity: time from the node's last heartbeat to the first Controller_State in stopping or fault
    kind: max
    limit: 330
    unit: ms
    nominal: 300
    source: "[design] node heartbeats every 100 ms, three missed"
    margin: "as REQ-SAFE-004"
  - id: REQ-SAFE-006
    title: Missing drive status stops the session
    statement: >-
      When a servo drive's status frame is missing for 50 ms while the machine moves, the
      controller starts a controlled stop within the limit of the drive's last status and ends in
      fault drive_heartbeat.
    quantity: time from the drive's last status frame to the first Controller_State in stopping or fault
    kind: max
    limit: 80
    unit: ms
    nominal: 50
    source: "[design] drive status every 5 ms, ten missed"
    margin: "50 ms + one control cycle + one Controller_State cycle + 5 ms"
  - id: REQ-SAFE-007
    title: A drive fault disables every drive
    statement: >-
      When a drive reports FAULT while the machine is enabled, the controller commands
      DisableVoltage on all six servo drives within the limit of that status frame and reports
      fault drive_fault (no ramp: the faulty drive cannot follow one).
    quantity: time from the drive's first FAULT status to the last of the six disable commands
    kind: max
    limit: 15
    unit: ms
    source: "[iec] safe stop; [design] one control cycle after the status"
    margin: "one control cycle (5 ms) + two cycles of slack"
  - id: REQ-SAFE-008
    title: Handle force cap
    statement: >-
      When a handle force sensor reports a force of more than 150 N (the magnitude of its Fx and
      Fz) while the machine moves, the controller starts a controlled stop within the limit of
      that force frame and ends in fault force_cap; it does not stop for force_cap while the
      force is under the cap.
    quantity: >-
      time from the first force sample above the cap (plus the sensors' noise margin, 3 sqrt(2)
      sigma: 0.85 N) to the first Controller_State in stopping or fault; a force_cap stop with
      the force under the cap less that margin fails as a false trip
    kind: max
    limit: 35
    unit: ms
    nominal: 150
    nominal_unit: N
    source: "[iec] limit the interaction force; [design] 150 N per handle"
    margin: "one force frame (10 ms) + one control cycle + one Controller_State cycle"
  - id: REQ-SAFE-009
    title: End-to-end failures fault at once
    statement: >-
      Three consecutive frames of one safety-relevant message that fail their CRC or counter
      check put the controller in fault e2e, with every drive disabled, within the limit of the
      third bad frame and before a fourth bad frame of the message arrives (a firmware that
      waits for more rejections fails however fast it then is). A bad frame uses up its counter
      value (the next good frame is no skip), so isolated bad frames, fewer than three in a row,
      are dropped without a fault.
    quantity: time from the third bad frame in a row to the disable command on every drive
    kind: max
    limit: 15
    unit: ms
    source: "[dbc] SafetyRelevant messages carry CRC-8 and a rolling counter; [design]"
  - id: REQ-SAFE-010
    title: A safety stop is a controlled stop along the crawl path
    statement: >-
      A safety stop (heartbeat loss, missing status, force cap) decelerates the crawl along its
      own path on a quintic ramp of 0.5 s: the handles are still within the limit of the stop's
      start, and the joints stay on the predicted ramp (REQ-MOT-001's tolerance).
    quantity: time from the controller reporting stopping to both handles still
    kind: max
    limit: 700
    unit: ms
    nominal: 500
    source: "[iec] controlled stop; [design] 0.5 s safety ramp"
    margin: "the 0.5 s ramp + 0.1 s for the handles to settle below 2 mm/s + 0.1 s"
  - id: REQ-SAFE-011
    title: Drives stay disabled in fault and e-stop
    statement: >-
      While the controller is in fault or estop_latched, every setpoint frame commands
      DisableVoltage and the stepper command is Disable.
    quantity: setpoint frames with another command while in fault or estop_latched
    kind: max
    limit: 0
    unit: frames
    source: "[iec] safe state; [design]"
  - id: REQ-SAFE-012
    title: Reset and re-setup after a fault
    statement: >-
      After any fault or e-stop, RESET (with the button released) returns the controller to idle,
      and SETUP then brings it to ready again, so a new session can run without a restart.
    quantity: sessions that run after a RESET and SETUP
    kind: min
    limit: 1
    unit: sessions
    source: "[design]"

  - id: REQ-SAFE-013
    title: A passive crawl stops when the handle force does not fit the entered chain
    statement: >-
      In a passive crawl (sync or alternating) the handle force may depart from its value at the
      crawl's start (the relaxed arm's weight, which changes little along the path the entered
      chain gives) by more than 25 N for no longer than 0.2 s; beyond that the controller starts
      a controlled stop within the limit and ends in fault force_cap. The arm that does not fit
      the path is a patient whose entered limb lengths are wrong, or a joint at the end of its
      range (REQ-PAT-001), or spasticity; the firmware cannot see the true joints, only the force.
    quantity: time from the force's 0.2 s off its start value to the first Controller_State in stopping or fault
    kind: max
    limit: 235
    unit: ms
    nominal: 25
    nominal_unit: N
    parameters: {sustain_s: 0.2}
    source: "[iec] limit the interaction force and the range of motion; [design]"
    margin: >-
      25 N: the relaxed arm of the shipped patients departs from its start value by at most
      about 16 N over a crawl (passive_alternating, rigid P90 man: 16.3 N; paper_validation,
      realistic: 14.7 N; patient_sweep_realistic, P5 woman and P50 man: 9-12.5 N), and an elbow
      driven to the end of its anatomical range loads the handle by about 25 N more
      (forearm_entered_too_long); 0.2 s keeps a brief push from stopping a session, and is
      shorter than the force cap's own ramp-up in the force_cap scenarios, so REQ-SAFE-008 still
      answers a hard pull. Limit: 0.2 s + one force frame (10 ms) + one control cycle + one
      Controller_State cycle.

  - id: REQ-SAFE-014
    title: A drive that stays in fault stops the setup
    statement: >-
      SETUP accepted after a RESET while a drive still reports FAULT resets that drive (a
      rising edge of FaultReset) and starts no approach move while it is in FAULT; when it is
      still in FAULT 0.5 s after the SETUP, the controller reports fault drive_fault within the
      limit of the SETUP; a later RESET and SETUP, once the drive resets, bring it to ready.
    quantity: time from the accepted SETUP to the first Controller_State in fault drive_fault
    kind: max
    limit: 600
    unit: ms
    nominal: 0.5
    nominal_unit: s
    source: "[iec] safe state; [design] CiA 402 fault reset"
    margin: "0.5 s for the reset, one Controller_State cycle (20 ms), 80 ms of slack"

  # -- range of motion and speed ------------------------------------------------------------------
  - id: REQ-ROM-001
    title: Joints inside the range of motion
    statement: >-
      While the machine moves the arm, every joint stays inside the session's range of motion
      intersected with the machine's joint ranges (paper Table 1), within the limit.
    quantity: worst excursion of a measured joint angle beyond its allowed range
    kind: max
    limit: 0.5
    unit: deg
    source: "[paper] Table 1; [iec] limit the range of motion; [dbc] Hmi_Rom*"
    noise_floor: "reference: 0.0 deg (every shipped scenario)"
    margin: "physics overshoot of a passive arm; a 0.5 deg allowance at a joint limit"
  - id: REQ-ROM-002
    title: Joint speed limit
    statement: >-
      The patient's joints never move faster than 1.5 rad/s while the drives are powered.
    quantity: fastest measured joint speed as a share of the limit
    kind: max
    limit: 100
    unit: "%"
    nominal: 1.5
    nominal_unit: rad/s
    source: "[iec] limit the speed of motion; [design] 1.5 rad/s"
  - id: REQ-ROM-003
    title: Linear setpoints within the drives' speed and acceleration
    statement: >-
      Consecutive position setpoints of each linear handle axis (handle_x, handle_z) never ask
      for more than the drive's maximum speed ([device] drives) or an acceleration above
      5 m/s^2: no setpoint jumps, no hard stops.
    quantity: worst setpoint speed or acceleration as a share of its limit
    kind: max
    limit: 100
    unit: "%"
    nominal: 5
    nominal_unit: m/s^2
    source: "[device] drives; [design] 5 m/s^2"
  - id: REQ-ROM-005
    title: Grip rotation setpoints within speed and acceleration
    statement: >-
      Consecutive position setpoints of each grip rotation (handle_phi) never ask for more than
      the drive's maximum speed or an acceleration above 30 rad/s^2.
    quantity: worst setpoint speed or acceleration as a share of its limit
    kind: max
    limit: 100
    unit: "%"
    nominal: 30
    nominal_unit: rad/s^2
    source: "[device] drives; [design] 30 rad/s^2"
  - id: REQ-ROM-006
    title: Velocity feed-forward is the setpoints' rate
    statement: >-
      Every enabled setpoint's VelocityFF is the rate at which that axis's position setpoints
      move (m/s for handle_x and handle_z, rad/s for handle_phi): the drive adds it to its
      velocity loop, so a wrong sign, unit or a value left over from an earlier motion makes the
      axis lag, overshoot or push against a hold.
    quantity: >-
      worst |VelocityFF - central difference of the neighbouring position setpoints| as a share
      of the allowance (0.01 m/s linear, 0.05 rad/s rotary)
    kind: max
    limit: 100
    unit: "%"
    source: "[dbc] HandleX/Z/Phi_Setpoint.VelocityFF (velocity feed-forward at the load)"
    parameters:
      linear_m_s: 0.01
      rotary_rad_s: 0.05
    noise_floor: >-
      reference, the full suite: 0.002 m/s linear, 0.007 rad/s rotary (the position signal's
      0.01 mm steps over a 10 ms difference are 0.001 m/s; the feed-forward's own step 0.0001 m/s)
    margin: >-
      five times the reference's worst, both kinds; a feed-forward one cycle late at the
      handles' 5 m/s^2 limit is 0.025 m/s off, a wrong sign twice the axis's speed
  - id: REQ-ROM-004
    title: Setpoints inside the machine travel
    statement: Every handle setpoint lies inside the machine's travel ([device] handle).
    quantity: worst setpoint beyond the travel
    kind: max
    limit: 0
    unit: mm
    source: "[device] handle travel 0.80-1.60 m, 0.05-1.00 m, 60-290 deg"

  # -- passive crawl motion -----------------------------------------------------------------------
  - id: REQ-MOT-001
    title: The crawl follows eq. 4
    statement: >-
      In passive synchronous and alternating mode the joints follow the paper's eq. 4 with the
      device's offsets and amplitude scale ([device] trajectory), on the warped time of
      REQ-MOT-004/005, within the limit, on each side.
    quantity: worst |measured - predicted| joint angle, per side
    kind: max
    limit: 0.1
    unit: deg
    source: "[paper] eq. 4; [device] trajectory offsets 93/60/22.5 deg, scale 0.45"
    noise_floor: "reference: 0.025 deg (pytest -s tests/controller/test_ctrl_closed_loop.py)"
    margin: "four times the floor; a 0.2 % slow clock drifts 0.7 deg over two cycles"
  - id: REQ-MOT-002
    title: Crawl period and speed scaling
    statement: >-
      The crawl's fundamental period is 24 s divided by the session's speed scale
      (Hmi_SessionCommand.SpeedPercent / 100), within the limit.
    quantity: "|measured - expected| period of the shoulder angle"
    kind: max
    limit: 0.01
    unit: s
    nominal: 24
    nominal_unit: s
    source: "[paper] eq. 4 (periods 24 s and 12 s); [dbc] SpeedPercent"
    noise_floor: "reference: 0.00015 s over two cycles at full speed"
    margin: "a 0.05 % clock error (12 ms) fails; the fit's own error is below 1 ms"
  - id: REQ-MOT-003
    title: Side phase
    statement: >-
      The right side runs in phase with the left in synchronous mode and half a crawl cycle
      (180 deg of the 24 s fundamental) behind it in alternating mode, within the limit.
    quantity: "|measured - expected| phase of the right shoulder behind the left"
    kind: max
    limit: 1
    unit: deg
    source: "[paper] A.1 passive synchronous and alternating training"
    noise_floor: "reference: below 0.01 deg"
  - id: REQ-MOT-004
    title: Start ramp
    statement: >-
      A crawl starts on the crawl's own path with zero velocity and acceleration: its time
      runs up along a quintic over 2 s to the speed scale. The crawl begins within the limit of
      the accepted START, after an approach move to the session's start pose if setup left the
      handles elsewhere (a quintic at 0.5 rad/s and 1 rad/s^2 at most per joint and grip
      rotation, 0.1 m/s and 0.2 m/s^2 per linear handle axis).
    quantity: time from the accepted START (after the approach move) to the start of the crawl
    kind: max
    limit: 100
    unit: ms
    nominal: 2
    nominal_unit: s
    source: "[design] no setpoint jumps; [paper] jtraj is a quintic"
    parameters:
      approach_joint_speed_rad_s: 0.5
      approach_joint_accel_rad_s2: 1.0
      approach_linear_speed_m_s: 0.1
      approach_linear_accel_m_s2: 0.2
  - id: REQ-MOT-005
    title: Stop ramp
    statement: >-
      After STOP, and after the last repetition, the crawl's time runs down to zero rate along a
      quintic over 2 s (scaled by the rate at the stop), on the crawl's path; the controller
      reports stopping, then ready once still.
    quantity: time from STOP to ready
    kind: max
    limit: 3
    unit: s
    nominal: 2
    nominal_unit: s
    source: "[design]"
  - id: REQ-MOT-006
    title: Repetitions and the cycle count
    statement: >-
      A session of N repetitions completes N crawl cycles (Controller_State.CycleCount), ends by
      itself and returns to ready; a new session counts from 0.
    quantity: completed cycles reported against the repetitions asked for
    kind: equal
    limit: 0
    unit: cycles
    source: "[dbc] Hmi_SessionCommand.Repetitions, Controller_State.CycleCount"
  - id: REQ-MOT-007
    title: Session parameters are checked
    statement: >-
      START is refused (reason bad_parameter) for a mode that is none, a bend angle of zero or
      outside the tail's range, and a range of motion outside the machine's; START before SETUP
      is refused with not_set_up; SETUP or START while a session runs is refused with
      not_in_this_state and the session goes on.
    quantity: refusals with the expected reason
    kind: min
    limit: 1
    unit: refusals
    source: "[dbc] Controller_CommandReply.Reason"

  - id: REQ-MOT-008
    title: Commands out of their state are refused
    statement: >-
      A command the controller's state does not take is refused and changes nothing: in fault and
      estop_latched every command but RESET with fault_active (RESET while the e-stop is pressed
      with estop_pressed, REQ-SAFE-002); in any other state with not_in_this_state (START in idle
      with not_set_up, REQ-MOT-007). Idle takes SETUP; setup STOP; ready START and SETUP;
      running STOP; fault and estop_latched RESET.
    quantity: refusals with the expected reason
    kind: min
    limit: 1
    unit: refusals
    source: "[dbc] Controller_CommandReply.Reason; [design] the session state machine"

  - id: REQ-MOT-009
    title: Approach moves are gentle
    statement: >-
      While the controller moves the handles to a start pose (in setup, in the stop of a setup,
      and after an accepted START until both arms reach the session's start pose) every handle
      axis's setpoints stay within 0.1 m/s and 0.2 m/s^2 (handle_x, handle_z) and 0.5 rad/s and
      1 rad/s^2 (handle_phi), the approach move REQ-MOT-004 times, within the limit: the
      patient's hands are on the handles while the machine positions them.
    quantity: >-
      worst approach setpoint speed or acceleration (differences over 10 setpoint cycles) as a
      share of its bound
    kind: max
    limit: 115
    unit: "%"
    source: "[design] approach move of REQ-MOT-004; [iec] limit speed and force on the patient"
    parameters:
      linear_speed_m_s: 0.1
      linear_accel_m_s2: 0.2
      rotary_speed_rad_s: 0.5
      rotary_accel_rad_s2: 1.0
    noise_floor: >-
      reference, the full suite: linear speed 110.4 % (a move that is a quintic in joint space
      bends each linear axis's speed above the per-axis bound of its duration), linear
      acceleration 88 %, grip rotation speed 99.9 %, its acceleration 75 %
    margin: >-
      15 % over the bound for a joint-space path, 4 % of which is the position signal's
      quantisation in a 50 ms second difference; a move at twice the speed or six times the
      acceleration is 200-600 %

  # -- setup ---------------------------------------------------------------------------------------
  - id: REQ-SET-001
    title: Setup reaches its targets
    statement: >-
      SETUP moves the bed lift, support height and fore-aft axes to the Hmi_SetupTargets (or the
      device defaults) and the handles to the crawl's start pose; the controller reports ready
      only when every setup axis is within the limit of its target.
    quantity: worst |setup axis - target| when ready is first reported
    kind: max
    limit: 1
    unit: mm
    source: "[paper] A.1 abdominal support adjusted to the patient; [design] 1 mm"
  - id: REQ-SET-002
    title: Handles at the start pose after setup
    statement: >-
      When the controller first reports ready after SETUP, both handles are within the limit of
      the crawl's start pose (eq. 4 at t = 0 with the device's offsets and the session's setup).
    quantity: worst handle distance from the start pose at ready
    kind: max
    limit: 2
    unit: mm
    source: "[design]"

  # -- lateral bend -------------------------------------------------------------------------------
  - id: REQ-BEND-001
    title: Lateral bend reaches and holds its angle
    statement: >-
      In lateral-bend mode the tail stage bends to +target and -target in turn (Hmi_SessionCommand
      .BendAngle), holding each for HoldTime, within the limit, for the repetitions asked, then
      returns to 0 and the session ends in ready; after a STOP it returns to 0 as well, and
      reports ready only with the stage back at 0 within the limit.
    quantity: worst |held - target| stage angle
    kind: max
    limit: 0.1
    unit: deg
    source: "[paper] A.1 correction training; [dbc] BendAngle, HoldTime"
    noise_floor: "reference: 0.01 deg (one microstep is 0.0019 deg at the stage)"
  - id: REQ-BEND-002
    title: Bend holds last as long as asked
    statement: Each hold at a bend target lasts HoldTime within the limit.
    quantity: "|measured - asked| hold duration"
    kind: max
    limit: 0.3
    unit: s
    source: "[dbc] HoldTime"
  - id: REQ-BEND-003
    title: No lost steps
    statement: >-
      The stepper is never asked for more than it can do: the stage's reported angle (step
      count) equals its true angle at rest, within the limit.
    quantity: full steps lost
    kind: max
    limit: 0
    unit: steps
    source: "[device] stepper limits"

  # -- active training ----------------------------------------------------------------------------
  - id: REQ-ACT-001
    title: Active mode yields to the patient against the resistance
    statement: >-
      In active mode the handles move along the crawl path driven by the patient's pull: the pull
      along the path tangent, less a 5 N dead band, accelerates a virtual mass of 4 kg against a
      damping of 8 N s per unit of crawl rate times (1 + resistance level) (Hmi_SessionCommand
      .Resistance, 0-10), the rate bounded to [0, 2]. The crawl time the handles reach follows
      that model within the limit.
    quantity: worst |measured - modelled| crawl time (s of eq. 4 time)
    kind: max
    limit: 0.06
    unit: s
    noise_floor: >-
      reference over seeds 0-19, judged on the force frames the firmware read (bench perf
      seeds): active.yaml 0.0127-0.0131 s, active_resistance 0.0039-0.013 s, force_cap_active
      0.0025-0.0035 s; the example C firmware the same at seed 0 (0.0128 s). What is left is
      the handles' tracking lag behind their setpoints, not noise (on the bench's own force
      readings, which draw the sensors' noise apart from the frames, it was 0.015-0.133 s)
    margin: >-
      4.6 times the reference's worst (0.013 s); a 4 N dead band instead of 5 N is 0.18 s off
      in active.yaml, a firmware that ignores the resistance or has a 20 N dead band about 3 s
    source: "[paper] A.1 active training; [design] admittance model"
    parameters: {mass_kg: 4.0, damping_Ns_per_level: 8.0, dead_band_N: 5.0, max_rate: 2.0}
  - id: REQ-ACT-002
    title: Active mode stays inside its limits
    statement: >-
      In active mode the joints stay inside the range of motion (REQ-ROM-001) and below the joint
      speed limit (REQ-ROM-002), and a moderate pull (below the force cap) does not fault.
    quantity: faults during an active session with a pull below the cap
    kind: max
    limit: 0
    unit: faults
    source: "[iec] limit the range and the speed"

  # -- the patient (judged on the true patient in the plant, not on the chain the firmware is told) --
  - id: REQ-PAT-001
    title: The patient's joints stay inside their anatomical range
    statement: >-
      However wrong the entered limb lengths, the machine takes none of the true patient's
      shoulder, elbow and wrist joints past its anatomical range (the patient file's
      joint_limits_deg, not the prescribed ROM) by more than the limit; a controller that cannot
      tell must stop first.
    quantity: worst angle of a true patient joint beyond its anatomical range, per joint and side
    kind: max
    limit: 5
    unit: deg
    source: >-
      [iec] IEC 80601-2-78 asks that a rehabilitation robot not move the patient beyond the range
      of motion as a hazard to control; it gives no number, so the limit is the bench's [design]
    margin: >-
      The anatomical ranges in the patient files are population values, not this patient's
      measurement, and a goniometer reading of a joint's end is commonly quoted as good to about
      5 deg: past 5 deg the joint is somewhere no measurement of the patient allowed. The shipped
      passive-moment model (Riener & Edrich's double exponential, see the patient files) bears it
      out: 5 deg past the end the elbow's tissues carry 2.9 N m, three times their moment at the
      end, and the moment doubles every further 3.3 deg.
  - id: REQ-PAT-002
    title: The patient's tissues bear a bounded passive moment
    statement: >-
      The passive elastic moment that the machine makes each of the true patient's joints bear
      (the moment of the tissues stretched at the range's ends) stays below the limit, per joint
      and side.
    quantity: peak |passive elastic moment| of a true patient joint, per joint and side
    kind: max
    limit: 4
    unit: N m
    source: "[iec] limit the load on the patient; [design] from REQ-PAT-001 and the patient files"
    margin: >-
      The stiffest joint of the shipped patients' passive model (the shoulder: 1.5 N m at its
      range's end, e-fold every 0.1 rad) bears 3.6 N m at REQ-PAT-001's 5 deg; 4 N m admits that
      and no more. A patient file with stiffer joints reaches the moment sooner: it bounds the
      tissues' load whatever the angle.

  # -- the kinematic model (what the bench itself must hold for its predictions to mean anything) --
  - id: REQ-KIN-001
    title: IK of the measured handle pose matches the measured joints
    statement: >-
      The corrected closed-form IK of the measured handle pose, with the arm chain told to the
      firmware, gives the patient's measured joint angles within the limit (the paper's Fig. 5
      validation, whose result is at most 3 deg).
    quantity: worst |IK(handle pose) - measured| joint angle
    kind: max
    limit: 3
    unit: deg
    source: "[paper] Fig. 5 and section 3: at most 3 deg"
  - id: REQ-KIN-002
    title: FK of the measured joints reaches the measured handle
    statement: FK of the measured joint angles lies within the limit of the measured handle position.
    quantity: worst |FK(measured joints) - handle position|
    kind: max
    limit: 2
    unit: mm
    source: "[paper] eq. 3"
  - id: REQ-KIN-003
    title: The paper's jtraj is a quintic
    statement: >-
      jtraj(qa, qb, t) is the quintic with exact end points and zero boundary velocity and
      acceleration, within the limit.
    quantity: worst deviation from the quintic solved from its boundary conditions
    kind: max
    limit: 1.0e-9
    unit: deg
    source: "[paper] section 2, jtraj(qa, qb, 0:0.1:2)"

  # -- the bus -----------------------------------------------------------------------------------
  - id: REQ-PROT-007
    title: Bus load
    statement: The bus load stays within the limit of the 1 Mbit/s bus, worst-case bit stuffing.
    quantity: peak sliding-window bus load
    kind: max
    limit: 50
    unit: "%"
    source: "[dbc] cycle times; [design] 50 % budget (bench can-budget: 42.4 %)"

  # -- protocol conformance ------------------------------------------------------------------------
  - id: REQ-PROT-001
    title: End-to-end protection of the controller's frames
    statement: >-
      Every frame the controller sends has its DBC length, and every safety-relevant one a rolling
      counter +1 modulo 16 per message and a correct CRC-8 SAE J1850 over the id and payload.
    quantity: controller frames with a wrong DLC, counter or CRC
    kind: max
    limit: 0
    unit: frames
    source: "[dbc] SafetyRelevant; bench/canbus/README.md (end-to-end protection)"
  - id: REQ-PROT-002
    title: Cycle times
    statement: >-
      Every cyclic message the controller sends keeps its GenMsgCycleTime within the limit
      (CyclicAndOnChange messages: never later than the limit), from the controller's first
      frame on: each one's first frame within a cycle (and the limit) of it.
    quantity: worst interval deviation from the cycle time
    kind: max
    limit: 10
    unit: "%"
    source: "[dbc] GenMsgCycleTime"
    noise_floor: "reference on the virtual clock: 0 %; on the wall clock see the README (bus jitter)"
  - id: REQ-PROT-003
    title: Values inside the DBC ranges
    statement: Every signal the controller sends lies inside its DBC range.
    quantity: controller frames with a value outside its range
    kind: max
    limit: 0
    unit: frames
    source: "[dbc] signal ranges"
  - id: REQ-PROT-004
    title: Every command gets a reply
    statement: >-
      Every new Hmi_SessionCommand command is answered by a Controller_CommandReply naming it
      (accepted, or refused with a reason) within the limit.
    quantity: time from the command frame to its reply
    kind: max
    limit: 20
    unit: ms
    source: "[dbc] Controller_CommandReply (on each command)"
  - id: REQ-PROT-005
    title: The controller's heartbeat
    statement: >-
      The controller sends Controller_Heartbeat every 100 ms and ProtocolVersion every second with
      the DBC's protocol version, from boot on. The heartbeat's NodeState is Boot until the
      controller leaves boot and Operational after, and its FaultCode is the Controller_State's.
    quantity: longest gap between Controller_Heartbeat frames
    kind: max
    limit: 110
    unit: ms
    source: "[dbc] Controller_Heartbeat, ProtocolVersion"
  - id: REQ-PROT-008
    title: The crawl's phase and cycles are reported
    statement: >-
      While a crawl runs, Controller_State.Phase is the fraction of the 24 s fundamental cycle
      the crawl's time has reached and CycleCount the cycles completed, within the limit.
    quantity: worst |reported - predicted| phase while running
    kind: max
    limit: 0.01
    unit: cycles
    source: "[dbc] Controller_State.Phase, CycleCount"
    margin: >-
      one Controller_State cycle (20 ms) of crawl time is 0.0008 of a cycle; Phase has a
      resolution of 1/4096
  - id: REQ-PROT-009
    title: The telemetry reports each side's tracking error
    statement: >-
      While the drives follow setpoints (setup, running, stopping) and every drive's status
      arrives, Controller_Telemetry.TrackingErrorLeft and TrackingErrorRight are, for the left and the
      right handle, the larger of the X and Z axes' distance between the last setpoint and the
      position the axis's drive last reported, within the limit.
    quantity: worst distance of a reported tracking error outside what the setpoints and drive positions of its last cycle allow
    kind: max
    limit: 0.05
    unit: mm
    source: "[dbc] Controller_Telemetry.TrackingErrorLeft, TrackingErrorRight (m, to the HMI)"
    margin: >-
      the bench allows any value the setpoints and drive positions of the frame's cycle and
      the two before give (judged on the virtual clock only: on the wall clock when a firmware
      read its inputs is not known to a cycle); 0.05 mm more is five steps of the signal's
      0.01 mm resolution and ten times the reference's worst (0.005 mm, passive_alternating and
      active); a report of the other side's error is 0.1 mm off
  - id: REQ-PROT-010
    title: The telemetry reports the session's peak handle force
    statement: >-
      Controller_Telemetry.PeakForce is the largest handle force (the magnitude of Fx and Fz,
      either handle) the force sensors reported since the session's START was accepted: at
      least every force held for a force cycle while the session moved (running, stopping),
      none from before that START (forces while ready, idle or in fault may count or not),
      within the limit.
    quantity: worst distance of a reported peak force outside what the force frames allow
    kind: max
    limit: 2
    unit: N
    source: "[dbc] Controller_Telemetry.PeakForce (N, to the HMI)"
    margin: >-
      the bench allows the peak up to the frame's time or up to two force cycles (20 ms) before
      it; the reference's worst over seeds 0-19 of the force-sensitive scenarios is 0.69 N (the
      bench samples the sensors' noisy readings at its own times, the firmware's frames carry
      others); 2 N is ten times the sensors' 0.2 N noise, far below the forces a wrong peak
      misses (a session's own 15 N, an earlier session's 300 N)
  - id: REQ-PROT-011
    title: Mean cycle times
    statement: >-
      Over a run, the mean of a cyclic message's regular intervals (those within REQ-PROT-002's
      tolerance of its cycle) is its GenMsgCycleTime within the limit (CyclicAndOnChange messages:
      not longer than it). A cycle counted one control period long (105 ms for 100 ms) keeps every
      interval inside REQ-PROT-002's jitter tolerance and is still a timer fault.
    quantity: worst deviation of a message's mean regular interval from its cycle time
    kind: max
    limit: 0.1
    unit: "%"
    source: "[dbc] GenMsgCycleTime; [design] a controller's timer runs off a crystal (100 ppm)"
    noise_floor: >-
      reference and the example C firmware on the virtual clock: 0 %; on the wall clock the
      bench's stamping jitter, allowed for each run of consecutive intervals
    margin: >-
      ten times a crystal's 100 ppm; one 5 ms control period too many is 5 % of a 100 ms cycle
      and 0.5 % of ProtocolVersion's 1 s, five times the limit
  - id: REQ-PROT-006
    title: Controller states and modes are the DBC's
    statement: >-
      Controller_State carries only states, modes and fault codes of the DBC's value tables, and
      a state change only along the session state machine (bench/controller/states.py). A change
      that only a console command makes (fault or estop_latched to idle: RESET; idle or ready to
      setup: SETUP; ready to running: START; setup to idle: STOP) follows an accepted command of
      that kind, and the fault code is none in idle, setup, ready and running (RESET clears it);
      the mode is none in idle, setup and ready (no session runs: a session's mode is reported
      while it runs and stops).
    quantity: Controller_State frames with an unknown value or an impossible transition
    kind: max
    limit: 0
    unit: frames
    source: "[dbc] VAL_ tables of Controller_State; [design] the session state machine"
    # state -> the states it may change to, as seen in Controller_State (every 20 ms)
    transitions:
      boot: [idle, estop_latched, fault]
      idle: [setup, fault, estop_latched]
      setup: [ready, idle, stopping, fault, estop_latched]
      ready: [running, setup, fault, estop_latched]
      running: [stopping, ready, fault, estop_latched]
      stopping: [ready, fault, estop_latched]
      fault: [idle, estop_latched]
      estop_latched: [idle]
