/* fw_math.c - see fw_math.h. Kept apart so that no call site can see through fw_pow. */
#include "fw_math.h"

#include <math.h>

double fw_pow(double x, double y)
{
    return pow(x, y);
}

/* CPython's float floor division and modulo (Objects/floatobject.c, _float_div_mod). */
static void div_mod(double vx, double wx, double *floordiv, double *mod)
{
    double m = fmod(vx, wx);
    double div = (vx - m) / wx;
    if (m != 0.0) {
        if ((wx < 0) != (m < 0)) {
            m += wx;
            div -= 1.0;
        }
    } else {
        m = copysign(0.0, wx);
    }
    if (div != 0.0) {
        double f = floor(div);
        if (div - f > 0.5) {
            f += 1.0;
        }
        *floordiv = f;
    } else {
        *floordiv = copysign(0.0, vx / wx);
    }
    *mod = m;
}

double fw_floordiv(double x, double y)
{
    double d, m;
    div_mod(x, y, &d, &m);
    return d;
}

double fw_mod(double x, double y)
{
    double d, m;
    div_mod(x, y, &d, &m);
    return m;
}

void fw_quintic_step(double u, double *s, double *ds, double *dds)
{
    double x = fw_min(fw_max(u, 0.0), 1.0);
    *s = fw_pow(x, 3.0) * (10.0 + x * (-15.0 + 6.0 * x));
    *ds = 30.0 * fw_pow(x, 2.0) * fw_pow(1.0 - x, 2.0);
    *dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x);
}

double fw_quintic_integral(double u)
{
    return fw_pow(u, 4.0) * (2.5 + u * (-3.0 + u));
}

void fw_stop_ramp(double t, double dur, double rise, double *share, double *distance)
{
    double hold = dur - rise, area, moment, d, w;
    t = fw_min(fw_max(t, 0.0), dur);
    if (t <= rise) {
        area = t * t / (2.0 * rise);
        moment = t * t * t / (6.0 * rise);
    } else if (t <= hold) {
        d = t - rise;
        area = rise / 2.0 + d;
        moment = rise * rise / 6.0 + rise / 2.0 * d + d * d / 2.0;
    } else {
        d = hold - rise;
        w = dur - t;
        area = hold - w * w / (2.0 * rise);
        moment = rise * rise / 6.0 + rise / 2.0 * d + d * d / 2.0 + hold * (t - hold) -
                 (rise * rise * rise - w * w * w) / (6.0 * rise);
    }
    *share = 1.0 - area / hold;
    *distance = t - moment / hold;
}

double fw_quintic_move_time(double distance, double max_speed, double max_accel)
{
    double d = fabs(distance);
    if (d == 0.0) {
        return 0.0;
    }
    /* a quintic step over T peaks at 1.875 D / T in speed and 5.7735 D / T^2 in acceleration */
    return fw_max(1.875 * d / max_speed, sqrt(5.773502691896258 * d / max_accel));
}
