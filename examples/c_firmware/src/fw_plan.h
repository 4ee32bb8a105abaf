/*
 * fw_plan.h - session motion plans as functions of time.
 *
 * A crawl session follows the eq. 4 crawl on a warped time tau(t): tau' rises from 0 to the
 * speed scale along a quintic over ramp_s, and falls back to 0 the same way at the end, so the
 * handles start and stop on the crawl's own path without a setpoint jump. N repetitions run tau
 * from 0 to N P (P the fundamental period). A patient's range of motion narrows each joint's
 * interval; a joint whose crawl does not fit is re-centred and its amplitude cut to fit.
 *
 * A lateral-bend session is 0 -> +bend, hold, -> 0, -> -bend, hold, -> 0, repeated, each move a
 * quintic sized to the stepper's limits (with a margin).
 */
#ifndef FW_PLAN_H
#define FW_PLAN_H

#include "fw_kin.h"

enum fw_plan_error {
    FW_PLAN_OK = 0,
    FW_PLAN_BAD_ARGUMENT,  /* speed, repetitions or ramp out of their domain */
    FW_PLAN_ROM_DISJOINT,  /* a joint's range of motion does not overlap the machine range */
    FW_PLAN_LEAVES_RANGE,  /* the crawl leaves a joint's allowed range */
    FW_PLAN_TOO_SHORT      /* the session is shorter than its start ramp */
};

struct fw_crawl_plan {
    struct fw_arm arm;          /* bounded by the machine range and the range of motion */
    struct fw_crawl_spec spec;  /* offsets and amplitudes fitted into it */
    double speed_scale;
    long repetitions;
    int alternating;            /* the right side half a crawl cycle after the left */
    double ramp_s;
    double period_s;            /* the fundamental (longest) period */
    double stop_t, stop_tau, stop_rate, stop_len; /* where the stop ramp starts, and its length */
};

/* A plan for this arm and crawl; rom is NULL or [joint][min, max]. On an error *joint names the
   joint at fault (or -1) and the plan is not usable. */
enum fw_plan_error fw_plan_init(struct fw_crawl_plan *p, const struct fw_arm *arm,
                                const struct fw_crawl_spec *spec, double speed_scale,
                                long repetitions, int alternating, double ramp_s,
                                const double (*rom)[2], int *joint);

/* The plan's end: stop ramp start + its length. */
double fw_plan_duration(const struct fw_crawl_plan *p);

/* tau(t) and its first two derivatives. */
void fw_plan_wave_time(const struct fw_crawl_plan *p, double t, double *tau, double *rate,
                       double *acc);

/* Begin the stop ramp at t (nothing when the plan already stops earlier). The ramp lasts
   ramp_s (the plan's own when ramp_s < 0) scaled by the crawl's rate at t. */
void fw_plan_request_stop(struct fw_crawl_plan *p, double t, double ramp_s);

/* The phase offset of side 0 (left) or 1 (right). */
double fw_plan_phase(const struct fw_crawl_plan *p, int side);

/* Handle pose and velocity of a side at plan time t, in the chain frame. */
void fw_plan_handle(const struct fw_crawl_plan *p, double t, int side, double pose[3],
                    double vel[3]);

struct fw_bend_plan {
    double bend_rad, hold_s;
    long repetitions;
    double max_speed_rad_s, max_accel_rad_s2;
    double move_s;
};

void fw_bend_init(struct fw_bend_plan *b, double bend_rad, double hold_s, long repetitions,
                  double max_speed_rad_s, double max_accel_rad_s2);
double fw_bend_duration(const struct fw_bend_plan *b);
/* Stage angle at plan time t. */
double fw_bend_angle(const struct fw_bend_plan *b, double t);

#endif /* FW_PLAN_H */
