/* fw_plan.c - see fw_plan.h; the arithmetic of the bench's bench/controller/plan.py. */
#include "fw_plan.h"

#include <math.h>

#include <stddef.h>

#include "fw_math.h"

#define BEND_MARGIN 0.8

enum fw_plan_error fw_plan_init(struct fw_crawl_plan *p, const struct fw_arm *arm,
                                const struct fw_crawl_spec *spec, double speed_scale,
                                long repetitions, int alternating, double ramp_s,
                                const double (*rom)[2], int *joint)
{
    double scale = spec->amplitude_scale;
    double v = speed_scale;
    int i;
    *joint = -1;
    if (!(speed_scale > 0 && isfinite(speed_scale)) || repetitions < 1 || ramp_s <= 0) {
        return FW_PLAN_BAD_ARGUMENT;
    }
    p->arm = *arm;
    p->spec = *spec;
    p->speed_scale = speed_scale;
    p->repetitions = repetitions;
    p->alternating = alternating;
    p->ramp_s = ramp_s;
    if (rom != NULL) { /* fit the crawl into machine range and range of motion */
        for (i = 0; i < 3; i++) {
            double lo = fw_max(arm->qmin[i], rom[i][0]);
            double hi = fw_min(arm->qmax[i], rom[i][1]);
            double half, centre;
            if (lo > hi) {
                *joint = i;
                return FW_PLAN_ROM_DISJOINT;
            }
            half = fw_min(scale * spec->amplitude_rad[i], 0.5 * (hi - lo));
            centre = fw_min(fw_max(spec->offset_rad[i], lo + half), hi - half);
            p->arm.qmin[i] = lo;
            p->arm.qmax[i] = hi;
            p->spec.offset_rad[i] = centre;
            p->spec.amplitude_rad[i] = scale > 0 ? half / scale : 0.0;
        }
    }
    if (!isfinite(scale)) {
        return FW_PLAN_BAD_ARGUMENT;
    }
    *joint = fw_crawl_leaves_range(&p->arm, &p->spec);
    if (*joint >= 0) {
        return FW_PLAN_LEAVES_RANGE;
    }
    p->period_s = p->spec.period_s[0];
    for (i = 1; i < 3; i++) {
        p->period_s = fw_max(p->period_s, p->spec.period_s[i]);
    }
    /* the natural end: tau reaches N P exactly when the stop ramp is over */
    p->stop_t = (double)repetitions * p->period_s / v;
    p->stop_tau = (double)repetitions * p->period_s - 0.5 * v * ramp_s;
    p->stop_rate = v;
    p->stop_len = ramp_s;
    if (p->stop_t < ramp_s) {
        return FW_PLAN_TOO_SHORT;
    }
    return FW_PLAN_OK;
}

double fw_plan_duration(const struct fw_crawl_plan *p)
{
    return p->stop_t + p->stop_len;
}

void fw_plan_wave_time(const struct fw_crawl_plan *p, double t, double *tau, double *rate,
                       double *acc)
{
    double s, ds, dds, u;
    if (t < 0) {
        *tau = *rate = *acc = 0.0;
        return;
    }
    if (t >= p->stop_t) {
        double w = p->stop_rate, ts = p->stop_t, tl = p->stop_len;
        u = fw_min(fw_max((t - ts) / tl, 0.0), 1.0);
        fw_quintic_step(u, &s, &ds, &dds);
        *tau = p->stop_tau + w * tl * (u - fw_quintic_integral(u));
        *rate = w * (1.0 - s);
        *acc = -w * ds / tl;
        return;
    }
    if (t < p->ramp_s) {
        double v = p->speed_scale, tr = p->ramp_s;
        u = fw_min(fw_max(t / tr, 0.0), 1.0);
        fw_quintic_step(u, &s, &ds, &dds);
        *tau = v * tr * fw_quintic_integral(u);
        *rate = v * s;
        *acc = v * ds / tr;
        return;
    }
    *tau = p->speed_scale * (t - 0.5 * p->ramp_s); /* full speed */
    *rate = p->speed_scale;
    *acc = 0.0;
}

void fw_plan_request_stop(struct fw_crawl_plan *p, double t, double ramp_s)
{
    double tau, rate, acc, ramp;
    if (t >= p->stop_t) {
        return;
    }
    fw_plan_wave_time(p, t, &tau, &rate, &acc);
    p->stop_t = t;
    p->stop_tau = tau;
    p->stop_rate = rate;
    ramp = ramp_s < 0 ? p->ramp_s : ramp_s;
    p->stop_len = fw_max(ramp * rate / p->speed_scale, 1e-3);
}

double fw_plan_phase(const struct fw_crawl_plan *p, int side)
{
    return (p->alternating && side == 1) ? FW_PI : 0.0;
}

void fw_plan_handle(const struct fw_crawl_plan *p, double t, int side, double pose[3],
                    double vel[3])
{
    double tau, rate, acc, q[3], dq[3], ddq[3], qd[3];
    int i;
    fw_plan_wave_time(p, t, &tau, &rate, &acc);
    fw_crawl(&p->spec, tau, fw_plan_phase(p, side), q, dq, ddq);
    for (i = 0; i < 3; i++) {
        qd[i] = dq[i] * rate;
    }
    fw_fk(&p->arm, q, pose);
    fw_handle_velocity(&p->arm, q, qd, vel);
}

void fw_bend_init(struct fw_bend_plan *b, double bend_rad, double hold_s, long repetitions,
                  double max_speed_rad_s, double max_accel_rad_s2)
{
    b->bend_rad = bend_rad;
    b->hold_s = hold_s;
    b->repetitions = repetitions;
    b->max_speed_rad_s = max_speed_rad_s;
    b->max_accel_rad_s2 = max_accel_rad_s2;
    b->move_s = fw_quintic_move_time(bend_rad, BEND_MARGIN * max_speed_rad_s,
                                     BEND_MARGIN * max_accel_rad_s2);
}

/* segment k of one repetition: its duration, start and end angle */
static void segment(const struct fw_bend_plan *b, int k, double *dur, double *a0, double *a1)
{
    double m = b->move_s, h = b->hold_s, x = b->bend_rad;
    static const double from[6] = {0, 1, 1, 0, -1, -1}, to[6] = {1, 1, 0, -1, -1, 0};
    *dur = (k == 1 || k == 4) ? h : m;
    *a0 = from[k] == 0 ? 0.0 : (from[k] > 0 ? x : -x);
    *a1 = to[k] == 0 ? 0.0 : (to[k] > 0 ? x : -x);
}

double fw_bend_duration(const struct fw_bend_plan *b)
{
    double total = 0.0, dur, a0, a1;
    long r;
    int k;
    for (r = 0; r < b->repetitions; r++) {
        for (k = 0; k < 6; k++) {
            segment(b, k, &dur, &a0, &a1);
            total += dur;
        }
    }
    return total;
}

double fw_bend_angle(const struct fw_bend_plan *b, double t)
{
    double ang = 0.0, t0 = 0.0, dur, a0, a1, s, ds, dds;
    long r;
    int k;
    for (r = 0; r < b->repetitions; r++) {
        for (k = 0; k < 6; k++) {
            if (t < t0) {
                return ang; /* every later segment starts later still */
            }
            segment(b, k, &dur, &a0, &a1);
            if (t >= t0 && t < t0 + dur && dur > 0) {
                fw_quintic_step((t - t0) / dur, &s, &ds, &dds);
                ang = a0 + (a1 - a0) * s;
            }
            t0 += dur;
        }
    }
    return ang;
}
