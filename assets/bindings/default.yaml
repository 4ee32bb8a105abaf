# yaml-language-server: $schema=../../bench/schemas/binding.schema.json
#
# The default protocol binding: every role the bench's emulated nodes read or write, mapped to
# Message.Signal of assets/trainer.dbc. A firmware team with its own DBC copies this file, points
# 'dbc' at their file and maps each role to their message and signal; no code changes.
# Rolling counters and CRCs are found as the signals named Counter and CRC; name others per
# message under 'e2e' (e.g.  e2e: {MyDriveCmd: {counter: AliveCtr, crc: Chksum}}).
name: default
description: The shipped crawl-trainer protocol (assets/trainer.dbc)
dbc: ../trainer.dbc
roles:
  # left.handle_x servo drive
  left.handle_x.setpoint.command: LeftHandleX_Setpoint.Command
  left.handle_x.setpoint.position: LeftHandleX_Setpoint.Position
  left.handle_x.setpoint.velocity: LeftHandleX_Setpoint.VelocityFF
  left.handle_x.setpoint.torque_limit: LeftHandleX_Setpoint.TorqueLimit
  left.handle_x.status.state: LeftHandleX_Status.State
  left.handle_x.status.position: LeftHandleX_Status.Position
  left.handle_x.status.velocity: LeftHandleX_Status.Velocity
  left.handle_x.status.torque: LeftHandleX_Status.Torque
  left.handle_x.status.fault: LeftHandleX_Status.FaultCode
  left.handle_x.heartbeat.state: LeftHandleX_Heartbeat.NodeState
  left.handle_x.heartbeat.fault: LeftHandleX_Heartbeat.FaultCode
  left.handle_x.heartbeat.protocol_major: LeftHandleX_Heartbeat.ProtocolMajor
  left.handle_x.heartbeat.protocol_minor: LeftHandleX_Heartbeat.ProtocolMinor
  # left.handle_z servo drive
  left.handle_z.setpoint.command: LeftHandleZ_Setpoint.Command
  left.handle_z.setpoint.position: LeftHandleZ_Setpoint.Position
  left.handle_z.setpoint.velocity: LeftHandleZ_Setpoint.VelocityFF
  left.handle_z.setpoint.torque_limit: LeftHandleZ_Setpoint.TorqueLimit
  left.handle_z.status.state: LeftHandleZ_Status.State
  left.handle_z.status.position: LeftHandleZ_Status.Position
  left.handle_z.status.velocity: LeftHandleZ_Status.Velocity
  left.handle_z.status.torque: LeftHandleZ_Status.Torque
  left.handle_z.status.fault: LeftHandleZ_Status.FaultCode
  left.handle_z.heartbeat.state: LeftHandleZ_Heartbeat.NodeState
  left.handle_z.heartbeat.fault: LeftHandleZ_Heartbeat.FaultCode
  left.handle_z.heartbeat.protocol_major: LeftHandleZ_Heartbeat.ProtocolMajor
  left.handle_z.heartbeat.protocol_minor: LeftHandleZ_Heartbeat.ProtocolMinor
  # left.handle_phi servo drive
  left.handle_phi.setpoint.command: LeftHandlePhi_Setpoint.Command
  left.handle_phi.setpoint.position: LeftHandlePhi_Setpoint.Position
  left.handle_phi.setpoint.velocity: LeftHandlePhi_Setpoint.VelocityFF
  left.handle_phi.setpoint.torque_limit: LeftHandlePhi_Setpoint.TorqueLimit
  left.handle_phi.status.state: LeftHandlePhi_Status.State
  left.handle_phi.status.position: LeftHandlePhi_Status.Position
  left.handle_phi.status.velocity: LeftHandlePhi_Status.Velocity
  left.handle_phi.status.torque: LeftHandlePhi_Status.Torque
  left.handle_phi.status.fault: LeftHandlePhi_Status.FaultCode
  left.handle_phi.heartbeat.state: LeftHandlePhi_Heartbeat.NodeState
  left.handle_phi.heartbeat.fault: LeftHandlePhi_Heartbeat.FaultCode
  left.handle_phi.heartbeat.protocol_major: LeftHandlePhi_Heartbeat.ProtocolMajor
  left.handle_phi.heartbeat.protocol_minor: LeftHandlePhi_Heartbeat.ProtocolMinor
  # right.handle_x servo drive
  right.handle_x.setpoint.command: RightHandleX_Setpoint.Command
  right.handle_x.setpoint.position: RightHandleX_Setpoint.Position
  right.handle_x.setpoint.velocity: RightHandleX_Setpoint.VelocityFF
  right.handle_x.setpoint.torque_limit: RightHandleX_Setpoint.TorqueLimit
  right.handle_x.status.state: RightHandleX_Status.State
  right.handle_x.status.position: RightHandleX_Status.Position
  right.handle_x.status.velocity: RightHandleX_Status.Velocity
  right.handle_x.status.torque: RightHandleX_Status.Torque
  right.handle_x.status.fault: RightHandleX_Status.FaultCode
  right.handle_x.heartbeat.state: RightHandleX_Heartbeat.NodeState
  right.handle_x.heartbeat.fault: RightHandleX_Heartbeat.FaultCode
  right.handle_x.heartbeat.protocol_major: RightHandleX_Heartbeat.ProtocolMajor
  right.handle_x.heartbeat.protocol_minor: RightHandleX_Heartbeat.ProtocolMinor
  # right.handle_z servo drive
  right.handle_z.setpoint.command: RightHandleZ_Setpoint.Command
  right.handle_z.setpoint.position: RightHandleZ_Setpoint.Position
  right.handle_z.setpoint.velocity: RightHandleZ_Setpoint.VelocityFF
  right.handle_z.setpoint.torque_limit: RightHandleZ_Setpoint.TorqueLimit
  right.handle_z.status.state: RightHandleZ_Status.State
  right.handle_z.status.position: RightHandleZ_Status.Position
  right.handle_z.status.velocity: RightHandleZ_Status.Velocity
  right.handle_z.status.torque: RightHandleZ_Status.Torque
  right.handle_z.status.fault: RightHandleZ_Status.FaultCode
  right.handle_z.heartbeat.state: RightHandleZ_Heartbeat.NodeState
  right.handle_z.heartbeat.fault: RightHandleZ_Heartbeat.FaultCode
  right.handle_z.heartbeat.protocol_major: RightHandleZ_Heartbeat.ProtocolMajor
  right.handle_z.heartbeat.protocol_minor: RightHandleZ_Heartbeat.ProtocolMinor
  # right.handle_phi servo drive
  right.handle_phi.setpoint.command: RightHandlePhi_Setpoint.Command
  right.handle_phi.setpoint.position: RightHandlePhi_Setpoint.Position
  right.handle_phi.setpoint.velocity: RightHandlePhi_Setpoint.VelocityFF
  right.handle_phi.setpoint.torque_limit: RightHandlePhi_Setpoint.TorqueLimit
  right.handle_phi.status.state: RightHandlePhi_Status.State
  right.handle_phi.status.position: RightHandlePhi_Status.Position
  right.handle_phi.status.velocity: RightHandlePhi_Status.Velocity
  right.handle_phi.status.torque: RightHandlePhi_Status.Torque
  right.handle_phi.status.fault: RightHandlePhi_Status.FaultCode
  right.handle_phi.heartbeat.state: RightHandlePhi_Heartbeat.NodeState
  right.handle_phi.heartbeat.fault: RightHandlePhi_Heartbeat.FaultCode
  right.handle_phi.heartbeat.protocol_major: RightHandlePhi_Heartbeat.ProtocolMajor
  right.handle_phi.heartbeat.protocol_minor: RightHandlePhi_Heartbeat.ProtocolMinor
  # tail lateral-bend stepper
  tail.bend.command.command: TailStepper_Command.Command
  tail.bend.command.target: TailStepper_Command.TargetAngle
  tail.bend.command.max_velocity: TailStepper_Command.MaxVelocity
  tail.bend.status.state: TailStepper_Status.State
  tail.bend.status.position: TailStepper_Status.Position
  tail.bend.status.steps: TailStepper_Status.StepCount
  tail.bend.status.lost_steps: TailStepper_Status.LostSteps
  tail.bend.status.at_target: TailStepper_Status.AtTarget
  tail.bend.status.fault: TailStepper_Status.FaultCode
  tail.bend.heartbeat.state: TailStepper_Heartbeat.NodeState
  tail.bend.heartbeat.fault: TailStepper_Heartbeat.FaultCode
  tail.bend.heartbeat.protocol_major: TailStepper_Heartbeat.ProtocolMajor
  tail.bend.heartbeat.protocol_minor: TailStepper_Heartbeat.ProtocolMinor
  # setup actuators
  setup.command.command: Setup_Command.Command
  setup.command.bed_lift: Setup_Command.BedLift
  setup.command.support_height: Setup_Command.SupportHeight
  setup.command.support_fore_aft: Setup_Command.SupportForeAft
  setup.status.state: Setup_Status.State
  setup.status.bed_lift: Setup_Status.BedLift
  setup.status.support_height: Setup_Status.SupportHeight
  setup.status.support_fore_aft: Setup_Status.SupportForeAft
  setup.heartbeat.state: SetupActuators_Heartbeat.NodeState
  setup.heartbeat.fault: SetupActuators_Heartbeat.FaultCode
  setup.heartbeat.protocol_major: SetupActuators_Heartbeat.ProtocolMajor
  setup.heartbeat.protocol_minor: SetupActuators_Heartbeat.ProtocolMinor
  # left handle force sensor
  left.force.reading.status: LeftHandleForce.Status
  left.force.reading.fx: LeftHandleForce.Fx
  left.force.reading.fz: LeftHandleForce.Fz
  left.force.reading.torque: LeftHandleForce.Torque
  left.force.heartbeat.state: LeftForceSensor_Heartbeat.NodeState
  left.force.heartbeat.fault: LeftForceSensor_Heartbeat.FaultCode
  left.force.heartbeat.protocol_major: LeftForceSensor_Heartbeat.ProtocolMajor
  left.force.heartbeat.protocol_minor: LeftForceSensor_Heartbeat.ProtocolMinor
  # right handle force sensor
  right.force.reading.status: RightHandleForce.Status
  right.force.reading.fx: RightHandleForce.Fx
  right.force.reading.fz: RightHandleForce.Fz
  right.force.reading.torque: RightHandleForce.Torque
  right.force.heartbeat.state: RightForceSensor_Heartbeat.NodeState
  right.force.heartbeat.fault: RightForceSensor_Heartbeat.FaultCode
  right.force.heartbeat.protocol_major: RightForceSensor_Heartbeat.ProtocolMajor
  right.force.heartbeat.protocol_minor: RightForceSensor_Heartbeat.ProtocolMinor
  # safety node
  safety.status.state: Safety_Status.SafetyState
  safety.status.estop_pressed: Safety_Status.EStopPressed
  safety.status.estop_latched: Safety_Status.EStopLatched
  safety.status.sto_active: Safety_Status.StoActive
  safety.status.reason: Safety_Status.Reason
  safety.status.limit_switches: Safety_Status.LimitSwitches
  safety.heartbeat.state: SafetyNode_Heartbeat.NodeState
  safety.heartbeat.fault: SafetyNode_Heartbeat.FaultCode
  safety.heartbeat.protocol_major: SafetyNode_Heartbeat.ProtocolMajor
  safety.heartbeat.protocol_minor: SafetyNode_Heartbeat.ProtocolMinor
  # therapist console
  hmi.session.command: Hmi_SessionCommand.Command
  hmi.session.mode: Hmi_SessionCommand.Mode
  hmi.session.resistance: Hmi_SessionCommand.Resistance
  hmi.session.speed_percent: Hmi_SessionCommand.SpeedPercent
  hmi.session.repetitions: Hmi_SessionCommand.Repetitions
  hmi.session.bend_angle: Hmi_SessionCommand.BendAngle
  hmi.session.hold_time: Hmi_SessionCommand.HoldTime
  hmi.patient.abdomen_to_shoulder: Hmi_PatientSetup.AbdomenToShoulder
  hmi.patient.upper_arm: Hmi_PatientSetup.UpperArm
  hmi.patient.forearm: Hmi_PatientSetup.Forearm
  hmi.patient.wrist_to_grip: Hmi_PatientSetup.WristToGrip
  hmi.setup.bed_lift: Hmi_SetupTargets.BedLift
  hmi.setup.support_height: Hmi_SetupTargets.SupportHeight
  hmi.setup.support_fore_aft: Hmi_SetupTargets.SupportForeAft
  hmi.rom.shoulder.min: Hmi_RomShoulder.Min
  hmi.rom.shoulder.max: Hmi_RomShoulder.Max
  hmi.rom.elbow.min: Hmi_RomElbow.Min
  hmi.rom.elbow.max: Hmi_RomElbow.Max
  hmi.rom.wrist.min: Hmi_RomWrist.Min
  hmi.rom.wrist.max: Hmi_RomWrist.Max
  hmi.heartbeat.state: HMI_Heartbeat.NodeState
  hmi.heartbeat.fault: HMI_Heartbeat.FaultCode
  hmi.heartbeat.protocol_major: HMI_Heartbeat.ProtocolMajor
  hmi.heartbeat.protocol_minor: HMI_Heartbeat.ProtocolMinor
  # controller
  controller.state.state: Controller_State.State
  controller.state.mode: Controller_State.Mode
  controller.state.phase: Controller_State.Phase
  controller.state.cycle_count: Controller_State.CycleCount
  controller.state.fault: Controller_State.FaultCode
  controller.reply.command: Controller_CommandReply.Command
  controller.reply.accepted: Controller_CommandReply.Accepted
  controller.reply.reason: Controller_CommandReply.Reason
  controller.reply.sequence: Controller_CommandReply.Sequence
  controller.telemetry.tracking_error_left: Controller_Telemetry.TrackingErrorLeft
  controller.telemetry.tracking_error_right: Controller_Telemetry.TrackingErrorRight
  controller.telemetry.peak_force: Controller_Telemetry.PeakForce
  controller.protocol.major: ProtocolVersion.Major
  controller.protocol.minor: ProtocolVersion.Minor
  controller.protocol.patch: ProtocolVersion.Patch
  controller.heartbeat.state: Controller_Heartbeat.NodeState
  controller.heartbeat.fault: Controller_Heartbeat.FaultCode
  controller.heartbeat.protocol_major: Controller_Heartbeat.ProtocolMajor
  controller.heartbeat.protocol_minor: Controller_Heartbeat.ProtocolMinor
