/* fw_states.c - see fw_states.h. */
#include "fw_states.h"

void fw_sm_init(struct fw_sm *sm)
{
    sm->state = FW_BOOT;
    sm->mode = FW_MODE_NONE;
    sm->fault = FW_FAULT_NONE;
    sm->estop_pressed = 0;
    sm->stop_target = FW_READY;
    sm->pending_fault = FW_FAULT_NONE;
}

/* which commands each state accepts */
static int allowed(enum fw_state st, enum fw_command cmd)
{
    switch (st) {
    case FW_IDLE: return cmd == FW_CMD_SETUP;
    case FW_SETUP: return cmd == FW_CMD_STOP;
    case FW_READY: return cmd == FW_CMD_START || cmd == FW_CMD_SETUP;
    case FW_RUNNING: return cmd == FW_CMD_STOP;
    case FW_FAULT: return cmd == FW_CMD_RESET;
    case FW_ESTOP_LATCHED: return cmd == FW_CMD_RESET;
    case FW_BOOT:
    case FW_STOPPING:
    default: return 0;
    }
}

static void begin_stop(struct fw_sm *sm, enum fw_state target, enum fw_fault code)
{
    /* a safety stop under way keeps its fault: a plain STOP cannot soften it */
    if (sm->state == FW_STOPPING && sm->stop_target == FW_FAULT) {
        return;
    }
    sm->state = FW_STOPPING;
    sm->stop_target = target;
    sm->pending_fault = code;
}

static enum fw_reject refusal(const struct fw_sm *sm, enum fw_command cmd, enum fw_mode mode)
{
    if (cmd <= FW_CMD_NONE || cmd > FW_CMD_RESET) {
        return FW_REJECT_UNKNOWN_COMMAND;
    }
    if (cmd == FW_CMD_RESET && sm->state == FW_ESTOP_LATCHED && sm->estop_pressed) {
        return FW_REJECT_ESTOP_PRESSED;
    }
    if (!allowed(sm->state, cmd)) {
        if (cmd == FW_CMD_START && sm->state == FW_IDLE) {
            return FW_REJECT_NOT_SET_UP;
        }
        if (sm->state == FW_FAULT || sm->state == FW_ESTOP_LATCHED) {
            return FW_REJECT_FAULT_ACTIVE;
        }
        return FW_REJECT_NOT_IN_THIS_STATE;
    }
    if (cmd == FW_CMD_START && mode == FW_MODE_NONE) {
        return FW_REJECT_BAD_PARAMETER;
    }
    return FW_REJECT_NONE;
}

enum fw_reject fw_sm_command(struct fw_sm *sm, enum fw_command cmd, enum fw_mode mode)
{
    enum fw_reject r = refusal(sm, cmd, mode);
    if (r != FW_REJECT_NONE) {
        return r;
    }
    switch (cmd) {
    case FW_CMD_SETUP:
        sm->state = FW_SETUP;
        break;
    case FW_CMD_START:
        sm->mode = mode;
        sm->state = FW_RUNNING;
        break;
    case FW_CMD_STOP:
        if (sm->state == FW_SETUP) {
            sm->state = FW_IDLE;
        } else {
            begin_stop(sm, FW_READY, FW_FAULT_NONE);
        }
        break;
    case FW_CMD_RESET:
        sm->fault = FW_FAULT_NONE;
        sm->mode = FW_MODE_NONE;
        sm->state = FW_IDLE;
        break;
    case FW_CMD_NONE:
    default:
        break;
    }
    return FW_REJECT_NONE;
}

void fw_sm_event(struct fw_sm *sm, enum fw_event ev)
{
    if (ev == FW_EV_ESTOP_PRESSED) {
        sm->estop_pressed = 1;
        sm->state = FW_ESTOP_LATCHED;
        sm->fault = FW_FAULT_ESTOP;
        return;
    }
    if (ev == FW_EV_ESTOP_RELEASED) {
        sm->estop_pressed = 0; /* stays latched until RESET */
        return;
    }
    if (sm->state == FW_ESTOP_LATCHED) {
        return;
    }
    if (ev == FW_EV_BOOT_DONE && sm->state == FW_BOOT) {
        sm->state = FW_IDLE;
    } else if (ev == FW_EV_SETUP_DONE && sm->state == FW_SETUP) {
        sm->state = FW_READY;
    } else if (ev == FW_EV_MOTION_DONE && sm->state == FW_RUNNING) {
        begin_stop(sm, FW_READY, FW_FAULT_NONE);
    } else if (ev == FW_EV_STILL && sm->state == FW_STOPPING) {
        sm->state = sm->stop_target;
        sm->fault = sm->pending_fault;
        if (sm->state == FW_READY) {
            sm->mode = FW_MODE_NONE;
        }
    }
}

void fw_sm_fail(struct fw_sm *sm, enum fw_fault code, int controlled)
{
    if (sm->state == FW_ESTOP_LATCHED || sm->state == FW_FAULT) {
        return;
    }
    if (controlled &&
        (sm->state == FW_RUNNING || sm->state == FW_SETUP || sm->state == FW_STOPPING)) {
        begin_stop(sm, FW_FAULT, code);
    } else {
        sm->state = FW_FAULT;
        sm->fault = code;
    }
}

int fw_sm_moving(const struct fw_sm *sm)
{
    return sm->state == FW_SETUP || sm->state == FW_RUNNING || sm->state == FW_STOPPING;
}
