/*
 * fw_states.h - the session state machine: pure logic, no CAN and no clock.
 *
 *   boot --(all nodes alive)--> idle --SETUP--> setup --(setup axes in place)--> ready
 *   ready --START(mode)--> running --STOP / end of repetitions--> stopping --(still)--> ready
 *   running --fail(force cap, heartbeat loss)--> stopping --(still)--> fault
 *   any --(e-stop pressed)--> estop_latched --RESET (e-stop released)--> idle
 *   any but estop_latched --fail(drive fault, end-to-end failure)--> fault --RESET--> idle
 *
 * The numbers are the DBC's value tables (Controller_State.State, .Mode, .FaultCode,
 * Hmi_SessionCommand.Command, Controller_CommandReply.Reason).
 */
#ifndef FW_STATES_H
#define FW_STATES_H

enum fw_state {
    FW_BOOT = 0,
    FW_IDLE = 1,
    FW_SETUP = 2,
    FW_READY = 3,
    FW_RUNNING = 4,
    FW_STOPPING = 5,
    FW_FAULT = 6,
    FW_ESTOP_LATCHED = 7
};

enum fw_mode {
    FW_MODE_NONE = 0,
    FW_MODE_PASSIVE_SYNC = 1,
    FW_MODE_PASSIVE_ALTERNATING = 2,
    FW_MODE_LATERAL_BEND = 3,
    FW_MODE_ACTIVE = 4
};

enum fw_command { FW_CMD_NONE = 0, FW_CMD_SETUP = 1, FW_CMD_START = 2, FW_CMD_STOP = 3,
                  FW_CMD_RESET = 4 };

enum fw_reject {
    FW_REJECT_NONE = 0,
    FW_REJECT_NOT_IN_THIS_STATE = 1,
    FW_REJECT_ESTOP_PRESSED = 2,
    FW_REJECT_NOT_SET_UP = 3,
    FW_REJECT_BAD_PARAMETER = 4,
    FW_REJECT_FAULT_ACTIVE = 5,
    FW_REJECT_UNKNOWN_COMMAND = 6
};

enum fw_fault {
    FW_FAULT_NONE = 0,
    FW_FAULT_ESTOP = 1,
    FW_FAULT_FORCE_CAP = 2,
    FW_FAULT_HMI_HEARTBEAT = 3,
    FW_FAULT_DRIVE_HEARTBEAT = 4,
    FW_FAULT_DRIVE_FAULT = 5,
    FW_FAULT_E2E = 6,
    FW_FAULT_RANGE = 7,
    FW_FAULT_PROTOCOL = 8
};

enum fw_event { FW_EV_BOOT_DONE, FW_EV_SETUP_DONE, FW_EV_MOTION_DONE, FW_EV_STILL,
                FW_EV_ESTOP_PRESSED, FW_EV_ESTOP_RELEASED };

struct fw_sm {
    enum fw_state state;
    enum fw_mode mode;
    enum fw_fault fault;
    int estop_pressed;
    enum fw_state stop_target; /* where a controlled stop ends: READY, or FAULT */
    enum fw_fault pending_fault;
};

void fw_sm_init(struct fw_sm *sm);
/* An HMI command: FW_REJECT_NONE when accepted (and done), else why it was refused. */
enum fw_reject fw_sm_command(struct fw_sm *sm, enum fw_command cmd, enum fw_mode mode);
void fw_sm_event(struct fw_sm *sm, enum fw_event ev);
/* A fault found by monitoring; controlled: a stop ramp first (from setup, running, stopping).
   The first fault wins. */
void fw_sm_fail(struct fw_sm *sm, enum fw_fault code, int controlled);
/* Whether the drives may follow a trajectory (setup, running, stopping). */
int fw_sm_moving(const struct fw_sm *sm);

#endif /* FW_STATES_H */
