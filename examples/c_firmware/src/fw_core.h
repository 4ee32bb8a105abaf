/*
 * fw_core.h - the trainer controller's hardware-free core.
 *
 * The core knows the protocol (assets/trainer.dbc through the cantools-generated codec) and the
 * machine (assets/device.yaml through the generated fw_device.h), and nothing of the hardware:
 * an adapter hands it the frames it received (fw_rx), calls fw_step once per control period
 * with the time, and sends what fw_tx gives back. One step:
 *
 *   1. reads the frames received since the last step (end-to-end checks, decode), each as if
 *      it arrived at this step's time;
 *   2. monitors: e-stop, heartbeat and status deadlines, drive faults, the handle force cap,
 *      repeated end-to-end failures; each drives the session state machine (fw_states.h);
 *   3. acts on a new HMI command (answered on Controller_CommandReply);
 *   4. computes this cycle's setpoints from the active motion (setup approach, crawl, bend,
 *      active admittance, stop ramp), checks them, and queues the setpoints and the cyclic
 *      frames due this cycle.
 *
 * A step reads no clock, does no I/O and never blocks; the same frames at the same times give
 * the same frames out. All state is in struct fw (no globals, no allocation).
 */
#ifndef FW_CORE_H
#define FW_CORE_H

#include <stdint.h>

#include "fw_plan.h"
#include "fw_states.h"

#define FW_FRAME_EXTENDED 0x1u /* 29-bit id */
#define FW_FRAME_REMOTE 0x2u
#define FW_FRAME_ERROR 0x4u

/* One classic CAN frame as the core sees it. */
struct fw_frame {
    uint32_t id; /* 11- or 29-bit identifier, no flags */
    uint8_t len; /* 0..8 */
    uint8_t flags;
    uint8_t data[8];
};

#define FW_AXES 6       /* left x, z, phi, right x, z, phi */
#define FW_NODES 11     /* the machine nodes whose heartbeat the controller watches */
#define FW_MESSAGES 64  /* room for every message of the DBC (counters, E2E state) */
#define FW_CYCLIC 7     /* messages sent at their own cycle */
#define FW_RX_QUEUE 1024
#define FW_TX_QUEUE 32

struct fw_drive_in {
    int state; /* CiA 402 state of the last status */
    double position, velocity;
    int fault;
    int seen;
    double status_t;
};

struct fw_setup_pose {
    double bed_lift, support_height, support_fore_aft;
};

struct fw_hmi_in {
    int mode;
    double speed_percent;
    long repetitions;
    double bend_rad, hold_s, resistance;
    int has_rom[3];
    double rom[3][2];
    int has_patient;
    double patient[4];
    int has_setup;
    struct fw_setup_pose setup;
};

enum fw_motion_kind { FW_MOTION_NONE, FW_MOTION_APPROACH, FW_MOTION_CRAWL, FW_MOTION_DECEL,
                      FW_MOTION_HOLD };

/* A quintic move of the handles: in joint space when both ends are reachable arm poses (the
   chain base moving along), else straight in axis space. */
struct fw_approach {
    double t0, dur;
    int joint_space;
    double start[FW_AXES], target[FW_AXES];
    double qa[2][3], qb[2][3];
    double b0[2], b1[2];
    struct fw_arm arm;
};

struct fw_motion {
    enum fw_motion_kind kind;
    struct fw_approach ap;             /* APPROACH; CRAWL before approach_end */
    double approach_end;               /* CRAWL */
    struct fw_setup_pose setup;        /* CRAWL */
    double p0[FW_AXES], v0[FW_AXES];   /* DECEL: from p0 at speed v0 down to still */
    double t0, dur;                    /* DECEL */
    double pos[FW_AXES], vel[FW_AXES]; /* HOLD */
};

struct fw_counters {
    unsigned long rx_frames, rx_rejected, rx_dropped;
    unsigned long tx_frames, tx_dropped, tx_refused;
};

struct fw {
    struct fw_sm sm;
    struct fw_drive_in drives[FW_AXES];
    int hb_seen[FW_NODES];
    double hb_t[FW_NODES];
    int hmi_seen;
    double hmi_t;
    struct fw_hmi_in hmi;
    double force[2][2]; /* side, (fx, fz) */
    int estop;
    int setup_seen;
    struct fw_setup_pose setup_meas;
    double stepper_pos;
    /* the stepper's and the setup actuators' last reported state, and whether the last frame
       to each while it reported its fault was a FaultReset (every other one: rising edges) */
    int node_state[2];
    int reset_phase[2];
    /* end-to-end state per message: bad frames in a row, last counter seen, next counter */
    int e2e_in_row[FW_MESSAGES];
    int rx_last[FW_MESSAGES];
    int tx_next[FW_MESSAGES];
    /* the last command's answer */
    int reply_command, reply_accepted, reply_reason, reply_sequence;
    int reply_due;
    int last_command;
    int fault_reset_cycles;
    uint64_t due_us[FW_CYCLIC];
    /* motion */
    double setpoints[FW_AXES], setpoint_vel[FW_AXES];
    struct fw_motion motion;
    double motion_end;
    int has_plan;
    struct fw_crawl_plan plan;
    double plan_t0;
    int has_bend;
    struct fw_bend_plan bend;
    double bend_t0;
    int bend_return;
    double bend_return_start, bend_return_t0, bend_return_dur;
    struct fw_setup_pose setup_pose;
    /* SETUP's path of the setup axes, along the approach's quintic (has_setup_path) */
    int has_setup_path;
    struct fw_setup_pose setup_from, setup_to;
    double setup_path_t0, setup_path_dur;
    double active_s, active_rate;
    int active_stopping;
    int has_tare;
    double tare[2][2];
    long cycle_count;
    double phase;
    double peak_force;
    int over_cap;
    int stop_pending;
    int setup_waiting; /* SETUP accepted while a drive reported FAULT: waiting for its reset */
    double setup_wait_t;
    double speed_limit[FW_AXES], accel_limit[FW_AXES];
    /* frames in and out */
    struct fw_frame rxq[FW_RX_QUEUE];
    int rx_n;
    struct fw_frame txq[FW_TX_QUEUE];
    int tx_n, tx_read;
    uint64_t now_us;
    struct fw_counters counters;
};

/* The feature list the core implements (bench.firmware.FEATURES names). */
#define FW_FEATURES "passive_sync,passive_alternating,lateral_bend,active,rom,patient_setup"

/* Power-on state; 0 on success. */
int fw_init(struct fw *fw);
/* A frame received from the bus: queued, handled at the next step. */
void fw_rx(struct fw *fw, const struct fw_frame *frame);
/* One control cycle at now_us (microseconds on the adapter's clock). */
void fw_step(struct fw *fw, uint64_t now_us);
/* The next frame the last step queued: 1 and *frame filled, or 0 when none is left. */
int fw_tx(struct fw *fw, struct fw_frame *frame);

#endif /* FW_CORE_H */
