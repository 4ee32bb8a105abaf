/*
 * fw_core.c - the controller core (see fw_core.h).
 *
 * It follows the bench's executable specification, bench/controller/reference.py, step for
 * step and formula for formula, so that the bench's predictions fit it as tightly as they fit
 * the reference.
 */
#include "fw_core.h"

#include <math.h>
#include <string.h>

#include "fw_dbc.h"
#include "fw_device.h"
#include "fw_e2e.h"
#include "fw_math.h"
#include "fw_params.h"
#include "fw_rx_table.h"
#include "trainer.h"

/* CiA 402 and node codes: the DBC's value tables */
enum { DRIVE_DISABLE_VOLTAGE = 0, DRIVE_SHUTDOWN = 1, DRIVE_ENABLE_OPERATION = 3,
       DRIVE_FAULT_RESET = 5 };
enum { DRIVE_SWITCH_ON_DISABLED = 1, DRIVE_STATE_FAULT = 7 };
enum { STEPPER_DISABLE = 0, STEPPER_ENABLE = 1, STEPPER_FAULT_RESET = 3, STEPPER_STATE_FAULT = 3 };
enum { SETUP_STOP = 0, SETUP_MOVE = 1, SETUP_FAULT_RESET = 2, SETUP_STATE_FAULT = 3 };
enum { NODE_TAIL_STEPPER = 0, NODE_SETUP_ACTUATORS = 1 }; /* fw->node_state, reset_phase */
enum { NODE_BOOT = 0, NODE_OPERATIONAL = 5 };

/* the cyclic messages, in the order they are sent after the setpoints */
enum { CY_STATE, CY_REPLY, CY_TELEMETRY, CY_HEARTBEAT, CY_VERSION, CY_STEPPER, CY_SETUP };
static const uint32_t cyclic_ms[FW_CYCLIC] = {
    TRAINER_CONTROLLER_STATE_CYCLE_TIME_MS,     TRAINER_CONTROLLER_COMMAND_REPLY_CYCLE_TIME_MS,
    TRAINER_CONTROLLER_TELEMETRY_CYCLE_TIME_MS, TRAINER_CONTROLLER_HEARTBEAT_CYCLE_TIME_MS,
    TRAINER_PROTOCOL_VERSION_CYCLE_TIME_MS,     TRAINER_TAIL_STEPPER_COMMAND_CYCLE_TIME_MS,
    TRAINER_SETUP_COMMAND_CYCLE_TIME_MS,
};

/* the heartbeats the controller watches, in the order of the reference's NODES */
static const uint32_t node_heartbeat[FW_NODES] = {
    TRAINER_LEFT_HANDLE_X_HEARTBEAT_FRAME_ID,    TRAINER_LEFT_HANDLE_Z_HEARTBEAT_FRAME_ID,
    TRAINER_LEFT_HANDLE_PHI_HEARTBEAT_FRAME_ID,  TRAINER_RIGHT_HANDLE_X_HEARTBEAT_FRAME_ID,
    TRAINER_RIGHT_HANDLE_Z_HEARTBEAT_FRAME_ID,   TRAINER_RIGHT_HANDLE_PHI_HEARTBEAT_FRAME_ID,
    TRAINER_TAIL_STEPPER_HEARTBEAT_FRAME_ID,     TRAINER_SETUP_ACTUATORS_HEARTBEAT_FRAME_ID,
    TRAINER_LEFT_FORCE_SENSOR_HEARTBEAT_FRAME_ID, TRAINER_RIGHT_FORCE_SENSOR_HEARTBEAT_FRAME_ID,
    TRAINER_SAFETY_NODE_HEARTBEAT_FRAME_ID,
};

static const double arm_lengths[4] = DEV_ARM_LENGTHS_M;
static const double joint_min[3] = DEV_JOINT_MIN_RAD;
static const double joint_max[3] = DEV_JOINT_MAX_RAD;
static const double crawl_periods[3] = DEV_CRAWL_PERIODS_S;
static const double crawl_amplitudes[3] = DEV_CRAWL_AMPLITUDES_RAD;
static const double crawl_offsets[3] = DEV_CRAWL_OFFSETS_RAD;
static const double crawl_sign[3] = DEV_CRAWL_WAVE_SIGN;
static const int crawl_is_cos[3] = DEV_CRAWL_WAVE_IS_COS;
static const double drive_rpm[3] = DEV_DRIVE_MAX_SPEED_RPM;
static const double drive_transmission[3] = DEV_DRIVE_TRANSMISSION_PER_REV;

static double clip(double v, double lo, double hi)
{
    if (!isfinite(v)) { /* what a node that set nothing sends: 0 clipped into the range */
        return fw_min(fw_max(0.0, lo), hi);
    }
    return fw_min(fw_max(v, lo), hi);
}

static int is_rot(int axis)
{
    return axis % 3 == 2;
}

/* ------------------------------------------------------------------------------ model */

static void crawl_spec(struct fw_crawl_spec *s)
{
    int i;
    for (i = 0; i < 3; i++) {
        s->period_s[i] = crawl_periods[i];
        s->amplitude_rad[i] = crawl_amplitudes[i];
        s->offset_rad[i] = crawl_offsets[i];
        s->sign[i] = crawl_sign[i];
        s->is_cos[i] = crawl_is_cos[i];
    }
    s->amplitude_scale = DEV_CRAWL_AMPLITUDE_SCALE;
}

/* The patient's arm chain (Hmi_PatientSetup, else the device's default), machine ranges. */
static void current_arm(const struct fw *fw, struct fw_arm *arm)
{
    const double *l = fw->hmi.has_patient ? fw->hmi.patient : arm_lengths;
    int i;
    arm->l1 = l[0];
    arm->l2 = l[1];
    arm->l3 = l[2];
    arm->l4 = l[3];
    for (i = 0; i < 3; i++) {
        arm->qmin[i] = joint_min[i];
        arm->qmax[i] = joint_max[i];
    }
}

static void default_setup(struct fw_setup_pose *p)
{
    p->bed_lift = DEV_BED_LIFT_DEFAULT_M;
    p->support_height = DEV_SUPPORT_HEIGHT_DEFAULT_M;
    p->support_fore_aft = DEV_SUPPORT_FORE_AFT_DEFAULT_M;
}

/* Machine X and Z of the chain base (the abdominal support pivot). */
static void setup_base(const struct fw_setup_pose *s, double *bx, double *bz)
{
    *bx = s->support_fore_aft;
    *bz = s->bed_lift + s->support_height + DEV_PIVOT_OFFSET_M;
}

static void pose_to_axes(const struct fw_setup_pose *s, const double pose[3], double axes[3])
{
    double bx, bz;
    setup_base(s, &bx, &bz);
    axes[0] = bx + pose[0];
    axes[1] = bz - pose[1];
    axes[2] = pose[2];
}

static void axes_to_pose(const struct fw_setup_pose *s, const double axes[3], double pose[3])
{
    double bx, bz;
    setup_base(s, &bx, &bz);
    pose[0] = axes[0] - bx;
    pose[1] = bz - axes[1];
    pose[2] = axes[2];
}

/* Where the handles are commanded now (or measured, before any command). */
static void current_axes(const struct fw *fw, double out[FW_AXES])
{
    int i;
    for (i = 0; i < FW_AXES; i++) {
        out[i] = isfinite(fw->setpoints[i]) ? fw->setpoints[i] : fw->drives[i].position;
    }
}

/* The range of motion of the HMI (a joint it did not send: the machine range), or NULL. */
static const double (*session_rom(const struct fw *fw, double rom[3][2]))[2]
{
    int i, any = 0;
    for (i = 0; i < 3; i++) {
        any |= fw->hmi.has_rom[i];
        rom[i][0] = fw->hmi.has_rom[i] ? fw->hmi.rom[i][0] : joint_min[i];
        rom[i][1] = fw->hmi.has_rom[i] ? fw->hmi.rom[i][1] : joint_max[i];
    }
    return any ? (const double (*)[2])rom : NULL;
}

static enum fw_plan_error crawl_plan(const struct fw *fw, enum fw_mode mode,
                                     struct fw_crawl_plan *p)
{
    struct fw_arm arm;
    struct fw_crawl_spec spec;
    double rom[3][2];
    long reps = fw->hmi.repetitions;
    int joint;
    current_arm(fw, &arm);
    crawl_spec(&spec);
    reps = reps ? (reps > 1 ? reps : 1) : FW_DEFAULT_REPETITIONS;
    return fw_plan_init(p, &arm, &spec, fw->hmi.speed_percent / 100.0, reps,
                        mode == FW_MODE_PASSIVE_ALTERNATING, FW_RAMP_S, session_rom(fw, rom),
                        &joint);
}

/* ---------------------------------------------------------------------------- motions */

static void approach_at(const struct fw_approach *a, double t, double pos[FW_AXES],
                        double vel[FW_AXES])
{
    double s, ds, dds;
    int i, side;
    if (!a->joint_space) {
        fw_quintic_step((t - a->t0) / a->dur, &s, &ds, &dds);
        for (i = 0; i < FW_AXES; i++) {
            pos[i] = a->start[i] + (a->target[i] - a->start[i]) * s;
            vel[i] = (a->target[i] - a->start[i]) * (ds / a->dur);
        }
        return;
    }
    fw_quintic_step((t - a->t0) / a->dur, &s, &ds, &dds);
    {
        double rate = ds / a->dur;
        double bx = a->b0[0] + (a->b1[0] - a->b0[0]) * s;
        double bz = a->b0[1] + (a->b1[1] - a->b0[1]) * s;
        double dbx = (a->b1[0] - a->b0[0]) * rate;
        double dbz = (a->b1[1] - a->b0[1]) * rate;
        for (side = 0; side < 2; side++) {
            const double *qa = a->qa[side], *qb = a->qb[side];
            double q[3], qd[3], p[3], v[3];
            for (i = 0; i < 3; i++) {
                q[i] = qa[i] + (qb[i] - qa[i]) * s;
                qd[i] = (qb[i] - qa[i]) * rate;
            }
            fw_fk(&a->arm, q, p);
            fw_handle_velocity(&a->arm, q, qd, v);
            pos[3 * side + 0] = bx + p[0];
            pos[3 * side + 1] = bz - p[1];
            pos[3 * side + 2] = p[2];
            vel[3 * side + 0] = dbx + v[0];
            vel[3 * side + 1] = dbz - v[1];
            vel[3 * side + 2] = v[2];
        }
    }
}

static void motion_at(const struct fw *fw, double t, double pos[FW_AXES], double vel[FW_AXES])
{
    const struct fw_motion *m = &fw->motion;
    int i, side;
    switch (m->kind) {
    case FW_MOTION_APPROACH:
        approach_at(&m->ap, t, pos, vel);
        return;
    case FW_MOTION_CRAWL: {
        double pose[2][3], pv[2][3], tp = t - fw->plan_t0;
        if (t < m->approach_end) {
            approach_at(&m->ap, t, pos, vel);
            return;
        }
        fw_plan_handle(&fw->plan, tp, 0, pose[0], pv[0]);
        if (fw_plan_phase(&fw->plan, 1) != fw_plan_phase(&fw->plan, 0)) {
            fw_plan_handle(&fw->plan, tp, 1, pose[1], pv[1]);
        } else { /* in sync mode both sides are one answer */
            memcpy(pose[1], pose[0], sizeof pose[0]);
            memcpy(pv[1], pv[0], sizeof pv[0]);
        }
        for (side = 0; side < 2; side++) {
            pose_to_axes(&m->setup, pose[side], &pos[3 * side]);
            vel[3 * side + 0] = pv[side][0];
            vel[3 * side + 1] = -pv[side][1];
            vel[3 * side + 2] = pv[side][2];
        }
        return;
    }
    case FW_MOTION_DECEL: {
        double share, distance;
        fw_stop_ramp(t - m->t0, m->dur, FW_STOP_RISE_S, &share, &distance);
        for (i = 0; i < FW_AXES; i++) {
            pos[i] = m->p0[i] + m->v0[i] * distance;
            vel[i] = m->v0[i] * share;
        }
        return;
    }
    case FW_MOTION_HOLD:
        memcpy(pos, m->pos, sizeof m->pos);
        memcpy(vel, m->vel, sizeof m->vel);
        return;
    case FW_MOTION_NONE:
    default:
        return;
    }
}

/* Whether two setup poses differ by no more than FW_SETUP_PATH_MIN_M on every axis. */
static int setup_near(const struct fw_setup_pose *a, const struct fw_setup_pose *b)
{
    double tol = FW_SETUP_PATH_MIN_M;
    return fabs(a->bed_lift - b->bed_lift) <= tol &&
           fabs(a->support_height - b->support_height) <= tol &&
           fabs(a->support_fore_aft - b->support_fore_aft) <= tol;
}

/* The setup axes' target now: along the approach's path while SETUP moves them. */
static struct fw_setup_pose setup_command_pose(const struct fw *fw, double now)
{
    struct fw_setup_pose p;
    const struct fw_setup_pose *a = &fw->setup_from, *b = &fw->setup_to;
    double s, ds, dds;
    if (!fw->has_setup_path || fw->sm.state != FW_SETUP) {
        return fw->setup_pose;
    }
    fw_quintic_step((now - fw->setup_path_t0) / fw->setup_path_dur, &s, &ds, &dds);
    p.bed_lift = a->bed_lift + (b->bed_lift - a->bed_lift) * s;
    p.support_height = a->support_height + (b->support_height - a->support_height) * s;
    p.support_fore_aft = a->support_fore_aft + (b->support_fore_aft - a->support_fore_aft) * s;
    return p;
}

/* A quintic move of the handles to target (axis positions): see struct fw_approach. */
static void move_to(struct fw *fw, double now, const double target[FW_AXES],
                    const struct fw_setup_pose *setup_to)
{
    struct fw_approach *a = &fw->motion.ap;
    struct fw_setup_pose s0, s1;
    double dur = FW_PERIOD_S, pose[3];
    int i, side, ok = 1;
    current_axes(fw, a->start);
    for (i = 0; i < FW_AXES; i++) {
        ok &= isfinite(a->start[i]) != 0;
    }
    if (!ok) {
        memcpy(a->start, target, sizeof a->start);
    }
    memcpy(a->target, target, sizeof a->target);
    for (i = 0; i < FW_AXES; i++) {
        double speed = is_rot(i) ? FW_APPROACH_SPEED_ROT : FW_APPROACH_SPEED;
        double accel = is_rot(i) ? FW_APPROACH_ACCEL_ROT : FW_APPROACH_ACCEL;
        dur = fw_max(dur, fw_quintic_move_time(target[i] - a->start[i], speed, accel));
    }
    s0 = fw->setup_seen ? fw->setup_meas : fw->setup_pose;
    s1 = setup_to != NULL ? *setup_to : fw->setup_pose;
    fw->has_setup_path = 0;
    if (setup_to != NULL && !setup_near(&s0, &s1)) {
        /* the support carries the patient's shoulder: the setup axes are commanded along the
         * same quintic as the handles' base, slowly enough that they keep up */
        static const double top[3] = DEV_SETUP_MAX_SPEED_M_S;
        const double d[3] = {s1.bed_lift - s0.bed_lift, s1.support_height - s0.support_height,
                             s1.support_fore_aft - s0.support_fore_aft};
        for (i = 0; i < 3; i++) {
            dur = fw_max(dur, fw_quintic_move_time(d[i], FW_SETUP_SPEED_SHARE * top[i],
                                                   FW_APPROACH_ACCEL));
        }
        fw->has_setup_path = 1;
        fw->setup_from = s0;
        fw->setup_to = s1;
        fw->setup_path_t0 = now;
    }
    current_arm(fw, &a->arm);
    a->joint_space = 1;
    for (side = 0; side < 2; side++) {
        axes_to_pose(&s0, &a->start[3 * side], pose);
        a->joint_space &= fw_ik(&a->arm, pose, a->qa[side]) == FW_IK_OK;
        axes_to_pose(&s1, &a->target[3 * side], pose);
        a->joint_space &= fw_ik(&a->arm, pose, a->qb[side]) == FW_IK_OK;
    }
    if (a->joint_space) {
        double dq = 0.0;
        for (side = 0; side < 2; side++) {
            double most = fabs(a->qb[side][0] - a->qa[side][0]);
            for (i = 1; i < 3; i++) {
                most = fw_max(most, fabs(a->qb[side][i] - a->qa[side][i]));
            }
            dq = side == 0 ? most : fw_max(dq, most);
        }
        dur = fw_max(dur, fw_quintic_move_time(dq, FW_APPROACH_SPEED_ROT, FW_APPROACH_ACCEL_ROT));
        setup_base(&s0, &a->b0[0], &a->b0[1]);
        setup_base(&s1, &a->b1[0], &a->b1[1]);
    }
    a->t0 = now;
    a->dur = dur;
    fw->setup_path_dur = dur;
    fw->motion.kind = FW_MOTION_APPROACH;
    fw->motion_end = now + dur;
}

static void start_pose_axes(const struct fw_crawl_plan *p, const struct fw_setup_pose *s,
                            double out[FW_AXES])
{
    int side;
    for (side = 0; side < 2; side++) {
        double pose[3], vel[3];
        fw_plan_handle(p, 0.0, side, pose, vel);
        pose_to_axes(s, pose, &out[3 * side]);
    }
}

static void begin_setup(struct fw *fw, double now)
{
    struct fw_crawl_plan plan;
    struct fw_arm arm;
    struct fw_crawl_spec spec;
    double target[FW_AXES];
    int joint;
    if (fw->hmi.has_setup) {
        fw->setup_pose = fw->hmi.setup;
    } else {
        default_setup(&fw->setup_pose);
    }
    current_arm(fw, &arm);
    crawl_spec(&spec);
    if (fw_plan_init(&plan, &arm, &spec, 1.0, 1, 0, FW_RAMP_S, NULL, &joint) != FW_PLAN_OK) {
        fw_sm_fail(&fw->sm, FW_FAULT_RANGE, 0); /* no start pose for this patient */
        return;
    }
    start_pose_axes(&plan, &fw->setup_pose, target);
    move_to(fw, now, target, &fw->setup_pose);
}

static void begin_session(struct fw *fw, double now, enum fw_mode mode)
{
    double start[FW_AXES];
    struct fw_approach approach;
    double approach_end;
    fw->cycle_count = 0;
    fw->phase = 0.0;
    fw->peak_force = 0.0;
    if (mode == FW_MODE_LATERAL_BEND) {
        double microsteps = DEV_STEPPER_STEPS_PER_REV * DEV_STEPPER_MICROSTEPS;
        double rate = DEV_STEPPER_MAX_STEP_RATE_HZ / microsteps;
        double acc = DEV_STEPPER_MAX_ACCEL_HZ_S / microsteps;
        double scale = 2 * FW_PI / DEV_TAIL_GEAR_RATIO;
        long reps = fw->hmi.repetitions > 1 ? fw->hmi.repetitions : 1;
        fw_bend_init(&fw->bend, fabs(fw->hmi.bend_rad), fw->hmi.hold_s, reps, rate * scale,
                     acc * scale);
        fw->has_bend = 1;
        fw->bend_t0 = now;
        return;
    }
    fw->has_bend = 0; /* a bend session before this one ended with its plan still set */
    if (crawl_plan(fw, mode, &fw->plan) != FW_PLAN_OK) { /* checked before START: a bug */
        fw_sm_fail(&fw->sm, FW_FAULT_RANGE, 0);
        return;
    }
    fw->has_plan = 1;
    start_pose_axes(&fw->plan, &fw->setup_pose, start);
    move_to(fw, now, start, NULL); /* a no-op length when setup left the handles there */
    fw->plan_t0 = fw->motion_end;
    fw->active_s = 0.0;
    fw->active_rate = 0.0;
    fw->active_stopping = 0;
    fw->has_tare = 0;
    if (mode == FW_MODE_ACTIVE) {
        return;
    }
    approach = fw->motion.ap;
    approach_end = fw->motion_end;
    fw->motion.kind = FW_MOTION_CRAWL;
    fw->motion.ap = approach;
    fw->motion.approach_end = approach_end;
    fw->motion.setup = fw->setup_pose;
    fw->motion_end = fw->plan_t0 + fw_plan_duration(&fw->plan);
}

/* Bring an approach move to rest within the approach's bounds, whatever the stop (REQ-MOT-009):
 * every axis decelerates at no more than its bound, reached and left over FW_STOP_RISE_S. */
static void decelerate(struct fw *fw, double now)
{
    struct fw_motion *m = &fw->motion;
    double most = 0.0;
    int i, nan_seen = 0;
    current_axes(fw, m->p0);
    memcpy(m->v0, fw->setpoint_vel, sizeof m->v0);
    for (i = 0; i < FW_AXES; i++) { /* the axis its bound binds most (NaN if any is NaN) */
        double bound = i % 3 == 2 ? FW_APPROACH_ACCEL_ROT : FW_APPROACH_ACCEL;
        double a = fabs(m->v0[i]) / bound;
        if (isnan(a)) {
            nan_seen = 1;
        } else if (i == 0 || a > most) {
            most = a;
        }
    }
    if (nan_seen) {
        most = NAN;
    }
    /* from the last setpoint, one period ago: a ramp starting now would repeat its position */
    m->t0 = now - FW_PERIOD_S;
    m->dur = fw_max(0.2, FW_STOP_RISE_S + most);
    m->kind = FW_MOTION_DECEL;
    fw->motion_end = m->t0 + m->dur;
    fw->has_plan = 0;
}

/* ramp_s < 0: the plan's own stop ramp */
static void begin_stop(struct fw *fw, double now, double ramp_s)
{
    if (fw->has_plan && fw->sm.mode == FW_MODE_ACTIVE && now >= fw->plan_t0) {
        fw->active_stopping = 1;
    } else if (fw->has_plan && now >= fw->plan_t0) {
        fw_plan_request_stop(&fw->plan, now - fw->plan_t0, ramp_s);
        fw->motion_end = fw->plan_t0 + fw_plan_duration(&fw->plan);
    } else if (fw->has_bend) {
        double start = fw->stepper_pos;
        fw->bend_return = 1;
        fw->bend_return_start = start;
        fw->bend_return_t0 = now;
        fw->bend_return_dur = fw_max(1.0, fabs(start) / fw_max(fw->bend.max_speed_rad_s * 0.5,
                                                                1e-6));
        fw->has_bend = 0;
    } else { /* an approach move: its own bounds, whatever the stop */
        decelerate(fw, now);
    }
}

/* ---------------------------------------------------------------------------- commands */

static void answer(struct fw *fw, int raw, int accepted, enum fw_reject reason)
{
    fw->reply_command = (raw >= 0 && raw <= 4) ? raw : 0;
    fw->reply_accepted = accepted;
    fw->reply_reason = (int)reason;
    fw->reply_sequence = (fw->reply_sequence + 1) % 256;
    fw->reply_due = 1;
}

/* Whether the crawl would take a handle outside the machine's travel from this setup (the
   path is one closed loop: its start ramp and a period, sampled every FW_TRAVEL_STEP_S). */
static int leaves_travel(const struct fw *fw, const struct fw_crawl_plan *p)
{
    static const double lo[3] = {DEV_HANDLE_X_MIN_M, DEV_HANDLE_Z_MIN_M, DEV_HANDLE_PHI_MIN_RAD};
    static const double hi[3] = {DEV_HANDLE_X_MAX_M, DEV_HANDLE_Z_MAX_M, DEV_HANDLE_PHI_MAX_RAD};
    double end = fw_min(fw_plan_duration(p), p->ramp_s + p->period_s / p->speed_scale);
    long k, n = (long)(end / FW_TRAVEL_STEP_S);
    int side, j;
    for (side = 0; side < 2; side++) {
        for (k = 0; k <= n; k++) {
            double pose[3], vel[3], axes[3];
            fw_plan_handle(p, (double)k * FW_TRAVEL_STEP_S, side, pose, vel);
            pose_to_axes(&fw->setup_pose, pose, axes);
            for (j = 0; j < 3; j++) {
                if (axes[j] < lo[j] - 1e-6 || axes[j] > hi[j] + 1e-6) {
                    return 1;
                }
            }
        }
    }
    return 0;
}

/* Whether the session parameters cannot run (START is refused with BAD_PARAMETER). */
static int session_problem(const struct fw *fw, enum fw_mode mode)
{
    struct fw_crawl_plan plan;
    if (mode == FW_MODE_NONE) {
        return 1; /* START needs a training mode */
    }
    if (mode == FW_MODE_PASSIVE_SYNC || mode == FW_MODE_PASSIVE_ALTERNATING ||
        mode == FW_MODE_ACTIVE) {
        return crawl_plan(fw, mode, &plan) != FW_PLAN_OK || leaves_travel(fw, &plan);
    }
    /* lateral bend: an angle in (0, the stage's range] */
    return fw->hmi.bend_rad == 0.0 ||
           !(DEV_TAIL_BEND_MIN_RAD <= fw->hmi.bend_rad &&
             fw->hmi.bend_rad <= DEV_TAIL_BEND_MAX_RAD);
}

/* RESET: nothing of the session a fault cut short (its motion, plan, stop ramps and last
   commanded velocities) may carry into the next SETUP. */
static void forget_session(struct fw *fw)
{
    int i;
    fw->motion.kind = FW_MOTION_NONE;
    fw->motion_end = INFINITY;
    fw->has_plan = 0;
    fw->has_bend = 0;
    fw->bend_return = 0;
    fw->stop_pending = 0;
    fw->active_stopping = 0;
    fw->active_s = 0.0;
    fw->active_rate = 0.0;
    fw->has_tare = 0;
    for (i = 0; i < FW_AXES; i++) {
        fw->setpoints[i] = NAN;
        fw->setpoint_vel[i] = 0.0;
    }
}

static int drive_in_fault(const struct fw *fw)
{
    int i;
    for (i = 0; i < FW_AXES; i++) {
        if (fw->drives[i].state == DRIVE_STATE_FAULT) {
            return 1;
        }
    }
    return 0;
}

static void command(struct fw *fw, int raw, double now)
{
    enum fw_mode mode;
    enum fw_reject r;
    if (raw < FW_CMD_NONE || raw > FW_CMD_RESET) {
        answer(fw, raw, 0, FW_REJECT_UNKNOWN_COMMAND);
        return;
    }
    mode = (fw->hmi.mode >= 0 && fw->hmi.mode <= FW_MODE_ACTIVE) ? (enum fw_mode)fw->hmi.mode
                                                                 : FW_MODE_NONE;
    if (raw == FW_CMD_START && fw->sm.state == FW_READY && session_problem(fw, mode)) {
        answer(fw, raw, 0, FW_REJECT_BAD_PARAMETER);
        return;
    }
    r = fw_sm_command(&fw->sm, (enum fw_command)raw, mode);
    answer(fw, raw, r == FW_REJECT_NONE, r);
    if (r != FW_REJECT_NONE) {
        return;
    }
    switch (raw) {
    case FW_CMD_SETUP:
        if (drive_in_fault(fw)) { /* right after RESET: reset them first, then move */
            fw->setup_waiting = 1;
            fw->setup_wait_t = now;
        } else {
            begin_setup(fw, now);
        }
        break;
    case FW_CMD_START:
        begin_session(fw, now, mode);
        break;
    case FW_CMD_STOP:
        begin_stop(fw, now, -1.0);
        break;
    case FW_CMD_RESET:
        fw->fault_reset_cycles = FW_FAULT_RESET_CYCLES;
        forget_session(fw);
        break;
    default:
        break;
    }
}

/* ---------------------------------------------------------------------------- receive */

#define DRIVE_STATUS(msg, axis)                                                              \
    do {                                                                                     \
        struct trainer_##msg##_t m;                                                          \
        struct fw_drive_in *d = &fw->drives[axis];                                           \
        trainer_##msg##_unpack(&m, f->data, f->len);                                         \
        d->state = m.state;                                                                  \
        d->position = trainer_##msg##_position_decode(m.position);                           \
        d->velocity = trainer_##msg##_velocity_decode(m.velocity);                           \
        d->fault = m.fault_code;                                                             \
        d->seen = 1;                                                                         \
        d->status_t = now;                                                                   \
    } while (0)

#define HMI_ROM(msg, joint)                                                                  \
    do {                                                                                     \
        struct trainer_##msg##_t m;                                                          \
        trainer_##msg##_unpack(&m, f->data, f->len);                                         \
        fw->hmi.has_rom[joint] = 1;                                                          \
        fw->hmi.rom[joint][0] = trainer_##msg##_min_decode(m.min);                           \
        fw->hmi.rom[joint][1] = trainer_##msg##_max_decode(m.max);                           \
    } while (0)

#define HANDLE_FORCE(msg, side)                                                              \
    do {                                                                                     \
        struct trainer_##msg##_t m;                                                          \
        trainer_##msg##_unpack(&m, f->data, f->len);                                         \
        fw->force[side][0] = trainer_##msg##_fx_decode(m.fx);                                \
        fw->force[side][1] = trainer_##msg##_fz_decode(m.fz);                                \
    } while (0)

static void on_session(struct fw *fw, const struct fw_frame *f, double now)
{
    struct trainer_hmi_session_command_t m;
    int cmd;
    trainer_hmi_session_command_unpack(&m, f->data, f->len);
    fw->hmi.mode = m.mode;
    fw->hmi.speed_percent = trainer_hmi_session_command_speed_percent_decode(m.speed_percent);
    fw->hmi.repetitions = m.repetitions;
    fw->hmi.bend_rad = trainer_hmi_session_command_bend_angle_decode(m.bend_angle);
    fw->hmi.hold_s = trainer_hmi_session_command_hold_time_decode(m.hold_time);
    fw->hmi.resistance = trainer_hmi_session_command_resistance_decode(m.resistance);
    cmd = m.command;
    if (cmd != fw->last_command) { /* one edge per command */
        fw->last_command = cmd;
        if (cmd != FW_CMD_NONE) {
            command(fw, cmd, now);
        }
    }
}

static void on_frame(struct fw *fw, const struct fw_frame *f, double now)
{
    int index, i;
    if (f->flags & (FW_FRAME_EXTENDED | FW_FRAME_REMOTE | FW_FRAME_ERROR)) {
        return; /* none of the protocol's */
    }
    index = fw_rx_index(f->id);
    if (index < 0 || index >= FW_MESSAGES) {
        return;
    }
    if (fw_e2e_check(index, f->data, f->len, &fw->rx_last[index]) != FW_RX_OK) {
        fw->counters.rx_rejected++;
        if (fw->e2e_in_row[index] < 255) {
            fw->e2e_in_row[index]++;
        }
        if (fw->e2e_in_row[index] >= FW_E2E_MAX_IN_ROW) {
            fw_sm_fail(&fw->sm, FW_FAULT_E2E, 0);
        }
        return;
    }
    fw->e2e_in_row[index] = 0;
    switch (f->id) {
    case TRAINER_LEFT_HANDLE_X_STATUS_FRAME_ID: DRIVE_STATUS(left_handle_x_status, 0); return;
    case TRAINER_LEFT_HANDLE_Z_STATUS_FRAME_ID: DRIVE_STATUS(left_handle_z_status, 1); return;
    case TRAINER_LEFT_HANDLE_PHI_STATUS_FRAME_ID: DRIVE_STATUS(left_handle_phi_status, 2); return;
    case TRAINER_RIGHT_HANDLE_X_STATUS_FRAME_ID: DRIVE_STATUS(right_handle_x_status, 3); return;
    case TRAINER_RIGHT_HANDLE_Z_STATUS_FRAME_ID: DRIVE_STATUS(right_handle_z_status, 4); return;
    case TRAINER_RIGHT_HANDLE_PHI_STATUS_FRAME_ID: DRIVE_STATUS(right_handle_phi_status, 5); return;
    case TRAINER_HMI_HEARTBEAT_FRAME_ID:
        fw->hmi_seen = 1;
        fw->hmi_t = now;
        return;
    case TRAINER_SAFETY_STATUS_FRAME_ID: {
        struct trainer_safety_status_t m;
        trainer_safety_status_unpack(&m, f->data, f->len);
        fw->estop = m.e_stop_pressed != 0;
        return;
    }
    case TRAINER_LEFT_HANDLE_FORCE_FRAME_ID: HANDLE_FORCE(left_handle_force, 0); return;
    case TRAINER_RIGHT_HANDLE_FORCE_FRAME_ID: HANDLE_FORCE(right_handle_force, 1); return;
    case TRAINER_SETUP_STATUS_FRAME_ID: {
        struct trainer_setup_status_t m;
        trainer_setup_status_unpack(&m, f->data, f->len);
        fw->setup_meas.bed_lift = trainer_setup_status_bed_lift_decode(m.bed_lift);
        fw->setup_meas.support_height =
            trainer_setup_status_support_height_decode(m.support_height);
        fw->setup_meas.support_fore_aft =
            trainer_setup_status_support_fore_aft_decode(m.support_fore_aft);
        fw->setup_seen = 1;
        fw->node_state[NODE_SETUP_ACTUATORS] = m.state;
        return;
    }
    case TRAINER_TAIL_STEPPER_STATUS_FRAME_ID: {
        struct trainer_tail_stepper_status_t m;
        trainer_tail_stepper_status_unpack(&m, f->data, f->len);
        fw->stepper_pos = trainer_tail_stepper_status_position_decode(m.position);
        fw->node_state[NODE_TAIL_STEPPER] = m.state;
        return;
    }
    case TRAINER_HMI_SESSION_COMMAND_FRAME_ID:
        on_session(fw, f, now);
        return;
    case TRAINER_HMI_ROM_SHOULDER_FRAME_ID: HMI_ROM(hmi_rom_shoulder, FW_SHOULDER); return;
    case TRAINER_HMI_ROM_ELBOW_FRAME_ID: HMI_ROM(hmi_rom_elbow, FW_ELBOW); return;
    case TRAINER_HMI_ROM_WRIST_FRAME_ID: HMI_ROM(hmi_rom_wrist, FW_WRIST); return;
    case TRAINER_HMI_PATIENT_SETUP_FRAME_ID: {
        struct trainer_hmi_patient_setup_t m;
        trainer_hmi_patient_setup_unpack(&m, f->data, f->len);
        fw->hmi.patient[0] =
            trainer_hmi_patient_setup_abdomen_to_shoulder_decode(m.abdomen_to_shoulder);
        fw->hmi.patient[1] = trainer_hmi_patient_setup_upper_arm_decode(m.upper_arm);
        fw->hmi.patient[2] = trainer_hmi_patient_setup_forearm_decode(m.forearm);
        fw->hmi.patient[3] = trainer_hmi_patient_setup_wrist_to_grip_decode(m.wrist_to_grip);
        fw->hmi.has_patient = 1;
        return;
    }
    case TRAINER_HMI_SETUP_TARGETS_FRAME_ID: {
        struct trainer_hmi_setup_targets_t m;
        trainer_hmi_setup_targets_unpack(&m, f->data, f->len);
        fw->hmi.setup.bed_lift = trainer_hmi_setup_targets_bed_lift_decode(m.bed_lift);
        fw->hmi.setup.support_height =
            trainer_hmi_setup_targets_support_height_decode(m.support_height);
        fw->hmi.setup.support_fore_aft =
            trainer_hmi_setup_targets_support_fore_aft_decode(m.support_fore_aft);
        fw->hmi.has_setup = 1;
        return;
    }
    default:
        for (i = 0; i < FW_NODES; i++) {
            if (f->id == node_heartbeat[i]) {
                fw->hb_seen[i] = 1;
                fw->hb_t[i] = now;
                return;
            }
        }
        return;
    }
}

/* ---------------------------------------------------------------------------- monitor */

static void monitor(struct fw *fw, double now)
{
    struct fw_sm *sm = &fw->sm;
    double peak;
    int i, over, waiting;
    if (fw->estop && sm->state != FW_ESTOP_LATCHED) {
        fw_sm_event(sm, FW_EV_ESTOP_PRESSED);
    } else if (!fw->estop && sm->estop_pressed) {
        fw_sm_event(sm, FW_EV_ESTOP_RELEASED);
    }
    if (sm->state == FW_BOOT) {
        int all = fw->setup_seen;
        for (i = 0; i < FW_NODES; i++) {
            all &= fw->hb_seen[i];
        }
        if (all) {
            fw_sm_event(sm, FW_EV_BOOT_DONE);
        }
        return;
    }
    if (sm->state == FW_FAULT || sm->state == FW_ESTOP_LATCHED) {
        return;
    }
    if (fw->hmi_seen && now - fw->hmi_t > FW_HMI_TIMEOUT_S) {
        fw_sm_fail(sm, FW_FAULT_HMI_HEARTBEAT, 1);
    }
    for (i = 0; i < FW_NODES; i++) {
        if (fw->hb_seen[i] && now - fw->hb_t[i] > FW_NODE_TIMEOUT_S) {
            fw_sm_fail(sm, FW_FAULT_DRIVE_HEARTBEAT, 1);
        }
    }
    /* a drive still in FAULT while SETUP waits for its reset is no new fault */
    waiting = fw->setup_waiting && sm->state == FW_SETUP;
    for (i = 0; i < FW_AXES; i++) {
        const struct fw_drive_in *d = &fw->drives[i];
        int late = d->seen && now - d->status_t > FW_STATUS_TIMEOUT_S;
        if (late && fw_sm_moving(sm)) {
            fw_sm_fail(sm, FW_FAULT_DRIVE_HEARTBEAT, 1);
        }
        if (d->state == DRIVE_STATE_FAULT && !waiting &&
            (sm->state == FW_SETUP || sm->state == FW_READY || sm->state == FW_RUNNING ||
             sm->state == FW_STOPPING)) {
            fw_sm_fail(sm, FW_FAULT_DRIVE_FAULT, 0);
        }
    }
    peak = fw_max(hypot(fw->force[0][0], fw->force[0][1]), hypot(fw->force[1][0], fw->force[1][1]));
    fw->peak_force = fw_max(fw->peak_force, peak);
    over = peak > FW_FORCE_CAP_N && fw_sm_moving(sm);
    if (over) {
        fw_sm_fail(sm, FW_FAULT_FORCE_CAP, 1);
    }
    fw->over_cap = over;
}

/* ---------------------------------------------------------------------------- control */

static int setup_reached(const struct fw *fw)
{
    const struct fw_setup_pose *a = &fw->setup_meas, *b = &fw->setup_pose;
    double tol = FW_SETUP_TOLERANCE_M;
    return fw->setup_seen && fabs(a->bed_lift - b->bed_lift) < tol &&
           fabs(a->support_height - b->support_height) < tol &&
           fabs(a->support_fore_aft - b->support_fore_aft) < tol;
}

static int still(struct fw *fw, double now)
{
    double fastest;
    int i;
    if (now < fw->motion_end) {
        return 0;
    }
    if (fw->bend_return) {
        if (now < fw->bend_return_t0 + fw->bend_return_dur || fabs(fw->stepper_pos) > 2e-3) {
            return 0;
        }
        fw->bend_return = 0;
    }
    fastest = fabs(fw->drives[0].velocity);
    for (i = 1; i < FW_AXES; i++) {
        fastest = fw_max(fastest, fabs(fw->drives[i].velocity));
    }
    return fastest < FW_STILL_SPEED;
}

/* A setpoint faster than its drive can go, or changing speed faster than allowed. */
static int rate_problem(const struct fw *fw, const double vel[FW_AXES])
{
    int i;
    for (i = 0; i < FW_AXES; i++) {
        if (fabs(vel[i]) > fw->speed_limit[i]) {
            return 1;
        }
        if (fabs(vel[i] - fw->setpoint_vel[i]) / FW_PERIOD_S > fw->accel_limit[i]) {
            return 1;
        }
    }
    return 0;
}

/* Check this cycle's setpoints; on a violation FAULT (range) and keep the last setpoints. */
static int safe(struct fw *fw, const double pos[FW_AXES], const double vel[FW_AXES], double now)
{
    int i, side, problem = 0;
    for (i = 0; i < FW_AXES; i++) {
        if (!isfinite(pos[i])) {
            problem = 1;
        }
    }
    if (!problem) {
        int on_plan = fw->sm.state == FW_RUNNING && now >= fw->plan_t0 && fw->has_plan;
        for (side = 0; side < 2 && !problem; side++) {
            const double *p = &pos[3 * side], *v = &vel[3 * side];
            if (!(DEV_HANDLE_X_MIN_M - 1e-6 <= p[0] && p[0] <= DEV_HANDLE_X_MAX_M + 1e-6 &&
                  DEV_HANDLE_Z_MIN_M - 1e-6 <= p[1] && p[1] <= DEV_HANDLE_Z_MAX_M + 1e-6 &&
                  DEV_HANDLE_PHI_MIN_RAD - 1e-6 <= p[2] && p[2] <= DEV_HANDLE_PHI_MAX_RAD + 1e-6)) {
                problem = 1; /* outside the machine travel */
                break;
            }
            if (on_plan) {
                double pose[3], q[3], qd[3], hv[3];
                axes_to_pose(&fw->setup_pose, p, pose);
                if (fw_ik(&fw->plan.arm, pose, q) != FW_IK_OK) {
                    problem = 1; /* outside the session's range of motion */
                    break;
                }
                hv[0] = v[0];
                hv[1] = -v[1];
                hv[2] = v[2];
                if (!fw_joint_velocity(&fw->plan.arm, q, hv, qd) ||
                    fw_max(fw_max(fabs(qd[0]), fabs(qd[1])), fabs(qd[2])) >
                        FW_JOINT_SPEED_LIMIT_RAD_S) {
                    problem = 1; /* a joint too fast */
                    break;
                }
            }
        }
        if (!problem) {
            problem = rate_problem(fw, vel);
        }
    }
    if (problem) {
        fw_sm_fail(&fw->sm, FW_FAULT_RANGE, 0);
        return 0;
    }
    return 1;
}

/* Handle axis positions of both sides at crawl time tau, and their d/dtau. */
static void crawl_axes(const struct fw *fw, double tau, double pos[FW_AXES], double der[FW_AXES])
{
    int side;
    for (side = 0; side < 2; side++) {
        double q[3], dq[3], ddq[3], pose[3], v[3];
        fw_crawl(&fw->plan.spec, tau, fw_plan_phase(&fw->plan, side), q, dq, ddq);
        fw_fk(&fw->plan.arm, q, pose);
        pose_to_axes(&fw->setup_pose, pose, &pos[3 * side]);
        fw_handle_velocity(&fw->plan.arm, q, dq, v);
        der[3 * side + 0] = v[0];
        der[3 * side + 1] = -v[1];
        der[3 * side + 2] = v[2];
    }
}

/* Active mode: the handles move along the crawl path, driven by the patient's pull against
   a virtual mass and a damping that grows with the resistance level. */
static void active(struct fw *fw, double now)
{
    double pos[FW_AXES], der[FW_AXES], pull = 0.0, band, damping, accel, end;
    double dt = FW_PERIOD_S;
    int side, i;
    if (!fw->has_plan || now < fw->plan_t0) {
        return;
    }
    if (!fw->has_tare) { /* the forces at session start, the arms' own weight */
        memcpy(fw->tare, fw->force, sizeof fw->tare);
        fw->has_tare = 1;
    }
    crawl_axes(fw, fw->active_s, pos, der);
    for (side = 0; side < 2; side++) {
        const double *d = &der[3 * side];
        double norm = sqrt(d[0] * d[0] + d[1] * d[1]);
        if (norm > 1e-9) {
            double fx = fw->force[side][0] - fw->tare[side][0];
            double fz = fw->force[side][1] - fw->tare[side][1];
            pull += (fx * d[0] + fz * d[1]) / norm;
        }
    }
    band = FW_ACTIVE_DEAD_BAND_N;
    pull = copysign(fw_max(fabs(pull) - band, 0.0), pull);
    if (fw->active_stopping) {
        pull = 0.0;
    }
    damping = FW_RESISTANCE_DAMPING_NS_PER_LEVEL * (1.0 + fw->hmi.resistance);
    accel = (pull - damping * fw->active_rate) / FW_ACTIVE_MASS_KG;
    if (fw->active_stopping) {
        accel = fw_min(accel, -FW_APPROACH_ACCEL);
    }
    fw->active_rate = fw_min(fw_max(fw->active_rate + accel * dt, 0.0), 2.0);
    end = fw->plan.period_s * (double)(fw->hmi.repetitions > 1 ? fw->hmi.repetitions : 1);
    fw->active_s = fw_min(fw->active_s + fw->active_rate * dt, end);
    crawl_axes(fw, fw->active_s, pos, der);
    fw->motion.kind = FW_MOTION_HOLD;
    for (i = 0; i < FW_AXES; i++) {
        fw->motion.pos[i] = pos[i];
        fw->motion.vel[i] = der[i] * fw->active_rate;
    }
    fw->motion_end = fw->active_rate == 0.0 ? now : INFINITY;
    fw->cycle_count = fw_trunc_long(fw_floordiv(fw->active_s, fw->plan.period_s));
    fw->phase = fw_mod(fw->active_s, fw->plan.period_s) / fw->plan.period_s;
    if (fw->active_s >= end) {
        fw_sm_event(&fw->sm, FW_EV_MOTION_DONE);
    }
}

static void crawl_progress(struct fw *fw, double tau)
{
    fw->cycle_count = fw_trunc_long(fw_floordiv(tau, fw->plan.period_s) + 1e-9);
    fw->phase = fw_mod(tau / fw->plan.period_s, 1.0);
}

/* SETUP accepted while a drive still reported FAULT (its fault reset under way): start the
   approach once every drive is out of FAULT, fault drive_fault if one stays in it. */
static void await_drives(struct fw *fw, double now)
{
    if (!drive_in_fault(fw)) {
        fw->setup_waiting = 0;
        begin_setup(fw, now);
    } else if (now - fw->setup_wait_t > FW_FAULT_RESET_TIMEOUT_S) {
        fw->setup_waiting = 0;
        fw_sm_fail(&fw->sm, FW_FAULT_DRIVE_FAULT, 0);
    }
}

static void control(struct fw *fw, double now)
{
    struct fw_sm *sm = &fw->sm;
    enum fw_state st = sm->state;
    int arrived, crawling;
    if (st == FW_STOPPING && fw->stop_pending) {
        begin_stop(fw, now, FW_SAFETY_RAMP_S);
        fw->stop_pending = 0;
    }
    if (fw->setup_waiting) {
        if (st == FW_SETUP) {
            await_drives(fw, now);
        } else { /* stopped, faulted or e-stopped while waiting */
            fw->setup_waiting = 0;
        }
    }
    arrived = fw->motion.kind != FW_MOTION_NONE && now >= fw->motion_end;
    if (st == FW_SETUP && arrived && setup_reached(fw)) {
        fw_sm_event(sm, FW_EV_SETUP_DONE);
    }
    if ((st == FW_RUNNING || st == FW_STOPPING) && sm->mode == FW_MODE_ACTIVE) {
        active(fw, now);
    }
    crawling = fw->has_plan && now >= fw->plan_t0 && sm->mode != FW_MODE_ACTIVE;
    if (crawling && (st == FW_RUNNING || st == FW_STOPPING)) {
        double tau, rate, acc;
        fw_plan_wave_time(&fw->plan, now - fw->plan_t0, &tau, &rate, &acc);
        crawl_progress(fw, tau);
    }
    if (st == FW_RUNNING) {
        if (fw->has_bend && now - fw->bend_t0 >= fw_bend_duration(&fw->bend)) {
            fw->cycle_count = fw->bend.repetitions;
            fw_sm_event(sm, FW_EV_MOTION_DONE);
        } else if (crawling && fw->has_plan && fw->plan.stop_t <= now - fw->plan_t0) {
            fw_sm_event(sm, FW_EV_MOTION_DONE);
        }
    }
    if (sm->state == FW_STOPPING && still(fw, now)) {
        if (crawling && fw->has_plan) { /* the cycles the stop ramp completed */
            double tau, rate, acc;
            fw_plan_wave_time(&fw->plan, fw_plan_duration(&fw->plan), &tau, &rate, &acc);
            crawl_progress(fw, tau);
        }
        fw_sm_event(sm, FW_EV_STILL);
        if (sm->state == FW_READY) {
            fw->motion.kind = FW_MOTION_NONE;
            fw->has_plan = 0;
        }
    }
    if (fw->motion.kind != FW_MOTION_NONE && fw_sm_moving(sm)) {
        double pos[FW_AXES], vel[FW_AXES];
        motion_at(fw, now, pos, vel);
        if (!safe(fw, pos, vel, now)) {
            return;
        }
        memcpy(fw->setpoints, pos, sizeof pos);
        memcpy(fw->setpoint_vel, vel, sizeof vel);
    } else if (sm->state == FW_READY || (sm->state == FW_RUNNING && fw->has_bend)) {
        memset(fw->setpoint_vel, 0, sizeof fw->setpoint_vel); /* hold where the motion ended */
    }
}

/* ---------------------------------------------------------------------------- send */

static void queue(struct fw *fw, uint32_t id, const uint8_t *data, int len, int index)
{
    struct fw_frame *out;
    int crc = index >= 0 ? fw_rx_msgs[index].crc_byte : -1;
    if (len < 0) { /* the codec refused a value */
        fw->counters.tx_refused++;
        return;
    }
    if (fw->tx_n >= FW_TX_QUEUE) {
        fw->counters.tx_dropped++;
        return;
    }
    out = &fw->txq[fw->tx_n++];
    out->id = id;
    out->len = (uint8_t)len;
    out->flags = 0;
    memcpy(out->data, data, (size_t)len);
    if (crc >= 0 && crc < len) {
        out->data[crc] = fw_e2e_crc(id, out->data, (uint8_t)len, crc);
    }
    fw->counters.tx_frames++;
}

/* The next rolling counter of a message (every transmission takes one, sent or not). */
static int next_counter(struct fw *fw, int index)
{
    int c = fw->tx_next[index];
    fw->tx_next[index] = (c + 1) % 16;
    return c;
}

#define SEND(fw, msg, MSG, m)                                                                \
    do {                                                                                     \
        uint8_t buf_[8];                                                                     \
        int index_ = fw_rx_index(TRAINER_##MSG##_FRAME_ID);                                   \
        int len_ = trainer_##msg##_pack(buf_, &(m), sizeof buf_);                             \
        queue(fw, TRAINER_##MSG##_FRAME_ID, buf_, ok_ ? len_ : -1, index_);                   \
    } while (0)

/* encode a physical value into field f of struct m; a value outside the DBC range (or NaN)
   refuses the whole frame, as the bench's codec does */
#define PUT(m, msg, field, value)                                                            \
    do {                                                                                     \
        double v_ = (value);                                                                 \
        if (trainer_##msg##_##field##_is_in_phys_range(v_)) {                                 \
            (m).field = trainer_##msg##_##field##_encode(v_);                                 \
        } else {                                                                             \
            ok_ = 0;                                                                         \
        }                                                                                    \
    } while (0)

#define SETPOINT(fw, msg, MSG, cmd, pos, vff)                                                \
    do {                                                                                     \
        struct trainer_##msg##_t m_;                                                         \
        int ok_ = 1;                                                                         \
        trainer_##msg##_init(&m_);                                                           \
        m_.counter = (uint8_t)next_counter(fw, fw_rx_index(TRAINER_##MSG##_FRAME_ID));        \
        PUT(m_, msg, command, clip(cmd, FW_DBC_##MSG##_COMMAND_MIN, FW_DBC_##MSG##_COMMAND_MAX)); \
        PUT(m_, msg, position,                                                               \
            clip(pos, FW_DBC_##MSG##_POSITION_MIN, FW_DBC_##MSG##_POSITION_MAX));             \
        PUT(m_, msg, velocity_ff,                                                            \
            clip(vff, FW_DBC_##MSG##_VELOCITY_FF_MIN, FW_DBC_##MSG##_VELOCITY_FF_MAX));       \
        PUT(m_, msg, torque_limit, clip(FW_TORQUE_LIMIT_PCT, FW_DBC_##MSG##_TORQUE_LIMIT_MIN, \
                                        FW_DBC_##MSG##_TORQUE_LIMIT_MAX));                   \
        SEND(fw, msg, MSG, m_);                                                              \
    } while (0)

static int drive_command(const struct fw *fw, const struct fw_drive_in *d)
{
    enum fw_state st = fw->sm.state;
    if (st == FW_FAULT || st == FW_ESTOP_LATCHED || st == FW_BOOT) {
        return DRIVE_DISABLE_VOLTAGE; /* never a fault reset while faulted (REQ-SAFE-011) */
    }
    if (fw->fault_reset_cycles > 0) {
        return DRIVE_FAULT_RESET;
    }
    if (st == FW_IDLE || (st == FW_SETUP && fw->setup_waiting)) {
        if (d->state == DRIVE_STATE_FAULT) {
            /* a drive left in FAULT (after an e-stop, say): reset it on a rising edge */
            int odd = (int)((fw->now_us / FW_PERIOD_US) % 2);
            return odd ? DRIVE_FAULT_RESET : DRIVE_DISABLE_VOLTAGE;
        }
        return DRIVE_DISABLE_VOLTAGE;
    }
    if (d->state == DRIVE_SWITCH_ON_DISABLED) {
        return DRIVE_SHUTDOWN;
    }
    return DRIVE_ENABLE_OPERATION;
}

static void send_setpoints(struct fw *fw)
{
    double setpoints[FW_AXES];
    int i;
    memcpy(setpoints, fw->setpoints, sizeof setpoints);
    for (i = 0; i < FW_AXES; i++) {
        const struct fw_drive_in *d = &fw->drives[i];
        int cmd = drive_command(fw, d);
        double p = setpoints[i]; /* the setpoint, else the measured position, else 0 */
        double vff = fw->setpoint_vel[i];
        if (!isfinite(p)) {
            p = isfinite(d->position) ? d->position : 0.0;
        }
        if (cmd != DRIVE_ENABLE_OPERATION) {
            vff = 0.0;
            p = isfinite(d->position) ? d->position : p;
            fw->setpoints[i] = NAN; /* re-enable bumpless, from the measured position */
            fw->setpoint_vel[i] = 0.0; /* and from rest: a disabled drive does not follow */
        }
        switch (i) {
        case 0: SETPOINT(fw, left_handle_x_setpoint, LEFT_HANDLE_X_SETPOINT, cmd, p, vff); break;
        case 1: SETPOINT(fw, left_handle_z_setpoint, LEFT_HANDLE_Z_SETPOINT, cmd, p, vff); break;
        case 2:
            SETPOINT(fw, left_handle_phi_setpoint, LEFT_HANDLE_PHI_SETPOINT, cmd, p, vff);
            break;
        case 3: SETPOINT(fw, right_handle_x_setpoint, RIGHT_HANDLE_X_SETPOINT, cmd, p, vff); break;
        case 4: SETPOINT(fw, right_handle_z_setpoint, RIGHT_HANDLE_Z_SETPOINT, cmd, p, vff); break;
        default:
            SETPOINT(fw, right_handle_phi_setpoint, RIGHT_HANDLE_PHI_SETPOINT, cmd, p, vff);
            break;
        }
    }
}

static void send_state(struct fw *fw)
{
    struct trainer_controller_state_t m;
    int ok_ = 1;
    trainer_controller_state_init(&m);
    m.counter = (uint8_t)next_counter(fw, fw_rx_index(TRAINER_CONTROLLER_STATE_FRAME_ID));
    PUT(m, controller_state, state, (double)fw->sm.state);
    PUT(m, controller_state, mode, (double)fw->sm.mode);
    PUT(m, controller_state, phase, fw_min(fw->phase, 0.9997));
    PUT(m, controller_state, cycle_count, (double)fw->cycle_count);
    PUT(m, controller_state, fault_code, (double)fw->sm.fault);
    SEND(fw, controller_state, CONTROLLER_STATE, m);
}

static void send_reply(struct fw *fw)
{
    struct trainer_controller_command_reply_t m;
    int ok_ = 1;
    trainer_controller_command_reply_init(&m);
    m.counter = (uint8_t)next_counter(fw, fw_rx_index(TRAINER_CONTROLLER_COMMAND_REPLY_FRAME_ID));
    PUT(m, controller_command_reply, command, (double)fw->reply_command);
    PUT(m, controller_command_reply, accepted, (double)fw->reply_accepted);
    PUT(m, controller_command_reply, reason, (double)fw->reply_reason);
    PUT(m, controller_command_reply, sequence, (double)fw->reply_sequence);
    SEND(fw, controller_command_reply, CONTROLLER_COMMAND_REPLY, m);
}

static void send_telemetry(struct fw *fw)
{
    struct trainer_controller_telemetry_t m;
    double errs[2];
    int ok_ = 1, side, j;
    for (side = 0; side < 2; side++) {
        double e = 0.0;
        for (j = 0; j < 2; j++) { /* x and z */
            int axis = 3 * side + j;
            if (isfinite(fw->setpoints[axis])) {
                e = fw_max(e, fabs(fw->setpoints[axis] - fw->drives[axis].position));
            }
        }
        errs[side] = e;
    }
    trainer_controller_telemetry_init(&m);
    m.counter = (uint8_t)next_counter(fw, fw_rx_index(TRAINER_CONTROLLER_TELEMETRY_FRAME_ID));
    PUT(m, controller_telemetry, tracking_error_left,
        clip(errs[0], FW_DBC_CONTROLLER_TELEMETRY_TRACKING_ERROR_LEFT_MIN,
             FW_DBC_CONTROLLER_TELEMETRY_TRACKING_ERROR_LEFT_MAX));
    PUT(m, controller_telemetry, tracking_error_right,
        clip(errs[1], FW_DBC_CONTROLLER_TELEMETRY_TRACKING_ERROR_RIGHT_MIN,
             FW_DBC_CONTROLLER_TELEMETRY_TRACKING_ERROR_RIGHT_MAX));
    PUT(m, controller_telemetry, peak_force,
        clip(fw->peak_force, FW_DBC_CONTROLLER_TELEMETRY_PEAK_FORCE_MIN,
             FW_DBC_CONTROLLER_TELEMETRY_PEAK_FORCE_MAX));
    SEND(fw, controller_telemetry, CONTROLLER_TELEMETRY, m);
}

static void send_heartbeat(struct fw *fw)
{
    struct trainer_controller_heartbeat_t m;
    int ok_ = 1;
    trainer_controller_heartbeat_init(&m);
    m.counter = (uint8_t)next_counter(fw, fw_rx_index(TRAINER_CONTROLLER_HEARTBEAT_FRAME_ID));
    PUT(m, controller_heartbeat, node_state,
        fw->sm.state != FW_BOOT ? (double)NODE_OPERATIONAL : (double)NODE_BOOT);
    PUT(m, controller_heartbeat, fault_code, (double)((int)fw->sm.fault & 0xF));
    PUT(m, controller_heartbeat, protocol_major, (double)FW_PROTOCOL_MAJOR);
    PUT(m, controller_heartbeat, protocol_minor, (double)FW_PROTOCOL_MINOR);
    SEND(fw, controller_heartbeat, CONTROLLER_HEARTBEAT, m);
}

static void send_version(struct fw *fw)
{
    struct trainer_protocol_version_t m;
    int ok_ = 1;
    trainer_protocol_version_init(&m);
    PUT(m, protocol_version, major, (double)FW_PROTOCOL_MAJOR);
    PUT(m, protocol_version, minor, (double)FW_PROTOCOL_MINOR);
    PUT(m, protocol_version, patch, (double)FW_PROTOCOL_PATCH);
    SEND(fw, protocol_version, PROTOCOL_VERSION, m);
}

/* A node left in its fault is reset before the machine is set up again, never in a session. */
static int resetting_state(enum fw_state st)
{
    return st == FW_IDLE || st == FW_SETUP;
}

/* Whether this frame to the stepper or the setup actuators is a FaultReset: every other
   frame while the node reports its fault (a rising edge each time), in idle and setup only
   (the caller's check). */
static int node_fault_reset(struct fw *fw, int node, int fault_state)
{
    if (fw->node_state[node] != fault_state) {
        fw->reset_phase[node] = 0;
        return 0;
    }
    fw->reset_phase[node] = !fw->reset_phase[node];
    return fw->reset_phase[node];
}

static void send_stepper(struct fw *fw, double now)
{
    struct trainer_tail_stepper_command_t m;
    enum fw_state st = fw->sm.state;
    double target;
    int cmd, ok_ = 1;
    if (fw->has_bend && st == FW_RUNNING) {
        double ang = fw_bend_angle(&fw->bend, now - fw->bend_t0);
        target = fw->hmi.bend_rad >= 0 ? ang : -ang;
    } else if (fw->bend_return) {
        double s, ds, dds;
        fw_quintic_step((now - fw->bend_return_t0) / fw->bend_return_dur, &s, &ds, &dds);
        target = fw->bend_return_start * (1.0 - s);
    } else {
        target = (st == FW_FAULT || st == FW_ESTOP_LATCHED) ? fw->stepper_pos : 0.0;
    }
    if (st == FW_FAULT || st == FW_ESTOP_LATCHED || st == FW_BOOT) {
        cmd = STEPPER_DISABLE;
    } else if (fw->fault_reset_cycles > 0 ||
               (resetting_state(st) &&
                node_fault_reset(fw, NODE_TAIL_STEPPER, STEPPER_STATE_FAULT))) {
        cmd = STEPPER_FAULT_RESET;
    } else {
        cmd = STEPPER_ENABLE;
    }
    trainer_tail_stepper_command_init(&m);
    m.counter = (uint8_t)next_counter(fw, fw_rx_index(TRAINER_TAIL_STEPPER_COMMAND_FRAME_ID));
    PUT(m, tail_stepper_command, command,
        clip(cmd, FW_DBC_TAIL_STEPPER_COMMAND_COMMAND_MIN,
             FW_DBC_TAIL_STEPPER_COMMAND_COMMAND_MAX));
    PUT(m, tail_stepper_command, target_angle,
        clip(target, FW_DBC_TAIL_STEPPER_COMMAND_TARGET_ANGLE_MIN,
             FW_DBC_TAIL_STEPPER_COMMAND_TARGET_ANGLE_MAX));
    PUT(m, tail_stepper_command, max_velocity,
        clip(FW_STEPPER_MAX_VELOCITY, FW_DBC_TAIL_STEPPER_COMMAND_MAX_VELOCITY_MIN,
             FW_DBC_TAIL_STEPPER_COMMAND_MAX_VELOCITY_MAX));
    SEND(fw, tail_stepper_command, TAIL_STEPPER_COMMAND, m);
}

static void send_setup(struct fw *fw)
{
    struct fw_setup_pose target = setup_command_pose(fw, (double)fw->now_us / 1e6);
    struct trainer_setup_command_t m;
    enum fw_state st = fw->sm.state;
    int cmd, ok_ = 1;
    int moving = st == FW_SETUP || st == FW_READY || st == FW_RUNNING || st == FW_STOPPING;
    cmd = moving ? SETUP_MOVE : SETUP_STOP;
    if (st != FW_FAULT && st != FW_ESTOP_LATCHED && st != FW_BOOT &&
        (fw->fault_reset_cycles > 0 ||
         (resetting_state(st) &&
          node_fault_reset(fw, NODE_SETUP_ACTUATORS, SETUP_STATE_FAULT)))) {
        cmd = SETUP_FAULT_RESET;
    }
    trainer_setup_command_init(&m);
    m.counter = (uint8_t)next_counter(fw, fw_rx_index(TRAINER_SETUP_COMMAND_FRAME_ID));
    PUT(m, setup_command, command, (double)cmd);
    PUT(m, setup_command, bed_lift, target.bed_lift);
    PUT(m, setup_command, support_height, target.support_height);
    PUT(m, setup_command, support_fore_aft, target.support_fore_aft);
    SEND(fw, setup_command, SETUP_COMMAND, m);
}

static void send(struct fw *fw, double now)
{
    uint64_t half_us = FW_PERIOD_US / 2;
    int k;
    send_setpoints(fw);
    for (k = 0; k < FW_CYCLIC; k++) {
        int forced = fw->reply_due && k == CY_REPLY;
        if (!forced && fw->now_us < fw->due_us[k]) {
            continue;
        }
        fw->due_us[k] = fw->now_us + (uint64_t)cyclic_ms[k] * 1000u - half_us;
        switch (k) {
        case CY_STATE: send_state(fw); break;
        case CY_REPLY: send_reply(fw); break;
        case CY_TELEMETRY: send_telemetry(fw); break;
        case CY_HEARTBEAT: send_heartbeat(fw); break;
        case CY_VERSION: send_version(fw); break;
        case CY_STEPPER: send_stepper(fw, now); break;
        default: send_setup(fw); break;
        }
    }
    fw->reply_due = 0;
    if (fw->fault_reset_cycles > 0) {
        fw->fault_reset_cycles--;
    }
}

/* ---------------------------------------------------------------------------- the API */

int fw_init(struct fw *fw)
{
    int i;
    memset(fw, 0, sizeof *fw);
    fw_sm_init(&fw->sm);
    if (fw_rx_msg_count > FW_MESSAGES) {
        return -1; /* the DBC has more messages than the core has room for */
    }
    for (i = 0; i < FW_AXES; i++) {
        fw->drives[i].position = NAN;
        fw->setpoints[i] = NAN;
        fw->speed_limit[i] = drive_rpm[i % 3] / 60.0 * drive_transmission[i % 3];
        fw->accel_limit[i] = is_rot(i) ? FW_MAX_ACCEL_RAD_S2 : FW_MAX_ACCEL_M_S2;
    }
    for (i = 0; i < FW_MESSAGES; i++) {
        fw->rx_last[i] = -1;
    }
    fw->hmi.speed_percent = 100.0;
    fw->hmi.repetitions = 1;
    default_setup(&fw->setup_pose);
    fw->motion_end = INFINITY;
    return 0;
}

void fw_rx(struct fw *fw, const struct fw_frame *frame)
{
    if (fw->rx_n >= FW_RX_QUEUE) {
        fw->counters.rx_dropped++;
        return;
    }
    fw->rxq[fw->rx_n++] = *frame;
    fw->counters.rx_frames++;
}

void fw_step(struct fw *fw, uint64_t now_us)
{
    double now = (double)now_us / 1e6;
    enum fw_state before;
    int i;
    fw->now_us = now_us;
    fw->counters.tx_dropped += (unsigned long)(fw->tx_n - fw->tx_read); /* never taken */
    fw->tx_n = fw->tx_read = 0;
    for (i = 0; i < fw->rx_n; i++) { /* inputs latched at the start of the step */
        on_frame(fw, &fw->rxq[i], now);
    }
    fw->rx_n = 0;
    before = fw->sm.state; /* a STOP command starts its own ramp; monitor stops start here */
    monitor(fw, now);
    if (fw->sm.state == FW_STOPPING && before != FW_STOPPING) {
        fw->stop_pending = 1;
    }
    control(fw, now);
    send(fw, now);
}

int fw_tx(struct fw *fw, struct fw_frame *frame)
{
    if (fw->tx_read >= fw->tx_n) {
        return 0;
    }
    *frame = fw->txq[fw->tx_read++];
    return 1;
}
