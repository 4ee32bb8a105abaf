/* fw_kin.c - see fw_kin.h. The formulas and their order of operations are the bench's
   bench/kinematics/single.py, so both give the same doubles. */
#include "fw_kin.h"

#include <math.h>

#include "fw_math.h"

#define TWO_PI (2.0 * FW_PI)
#define RANGE_TOL_RAD 1e-9      /* slack on the joint ranges */
#define SINGULAR_SIN_TOL 1e-6   /* |sin q2| below this: a straight or folded elbow */

void fw_crawl(const struct fw_crawl_spec *spec, double t, double phase_rad, double q[3],
              double qd[3], double qdd[3])
{
    double fundamental = spec->period_s[0];
    int i;
    for (i = 1; i < 3; i++) {
        fundamental = fw_max(fundamental, spec->period_s[i]);
    }
    for (i = 0; i < 3; i++) {
        double period = spec->period_s[i];
        double omega = 2.0 * FW_PI * 1.0 / period;
        double x = omega * t + phase_rad * (fundamental / period);
        double s = sin(x), c = cos(x);
        double w, wd, wdd;
        double amp = spec->sign[i] * spec->amplitude_scale * spec->amplitude_rad[i];
        if (spec->is_cos[i]) {
            w = c;
            wd = -s;
            wdd = -c;
        } else {
            w = s;
            wd = c;
            wdd = -s;
        }
        q[i] = spec->offset_rad[i] + amp * w;
        qd[i] = amp * omega * wd;
        qdd[i] = amp * fw_pow(omega, 2.0) * wdd;
    }
}

void fw_fk(const struct fw_arm *arm, const double q[3], double pose[3])
{
    double a12 = q[0] + q[1];
    double phi = a12 + q[2];
    pose[0] = arm->l1 + arm->l2 * cos(q[0]) + arm->l3 * cos(a12) + arm->l4 * cos(phi);
    pose[1] = arm->l2 * sin(q[0]) + arm->l3 * sin(a12) + arm->l4 * sin(phi);
    pose[2] = phi;
}

void fw_handle_velocity(const struct fw_arm *arm, const double q[3], const double qd[3],
                        double v[3])
{
    /* tip-ward partial sums: joint j moves every link from j on */
    double a12 = q[0] + q[1];
    double a123 = a12 + q[2];
    double s3 = arm->l4 * sin(a123), c3 = arm->l4 * cos(a123);
    double s2 = arm->l3 * sin(a12) + s3, c2 = arm->l3 * cos(a12) + c3;
    double s1 = arm->l2 * sin(q[0]) + s2, c1 = arm->l2 * cos(q[0]) + c2;
    v[0] = -s1 * qd[0] - s2 * qd[1] - s3 * qd[2];
    v[1] = c1 * qd[0] + c2 * qd[1] + c3 * qd[2];
    v[2] = qd[0] + qd[1] + qd[2];
}

int fw_joint_velocity(const struct fw_arm *arm, const double q[3], const double v[3],
                      double qd[3])
{
    double a12 = q[0] + q[1];
    double a123 = a12 + q[2];
    double s3 = arm->l4 * sin(a123), c3 = arm->l4 * cos(a123);
    double sa = arm->l3 * sin(a12), ca = arm->l3 * cos(a12);
    double s1 = arm->l2 * sin(q[0]), c1 = arm->l2 * cos(q[0]);
    double w = v[2]; /* the sum of the three joint rates */
    double ux = v[0] + s3 * w;
    double uy = v[1] - c3 * w;
    double det = sa * c1 - s1 * ca; /* l2 l3 sin q2 */
    double r1, r12;
    if (det == 0.0) {
        return 0;
    }
    r1 = (ca * ux + sa * uy) / det;
    r12 = -(c1 * ux + s1 * uy) / det;
    qd[0] = r1;
    qd[1] = r12 - r1;
    qd[2] = w - r12;
    return 1;
}

enum fw_ik_code fw_ik(const struct fw_arm *arm, const double pose[3], double q[3])
{
    double l1 = arm->l1, l2 = arm->l2, l3 = arm->l3, l4 = arm->l4;
    double c1 = 0.5 * (arm->qmin[0] + arm->qmax[0]);
    double c3 = 0.5 * (arm->qmin[2] + arm->qmax[2]);
    double px = pose[0], py = pose[1], phi = pose[2];
    double a = px - l1 - l4 * cos(phi);
    double bb = py - l4 * sin(phi);
    double r2 = a * a + bb * bb;
    double h = (r2 - (l2 * l2 + l3 * l3)) * (0.5 / (l2 * l3));
    int reach = fabs(h) <= 1.0;
    double hc = fw_min(fw_max(h, -1.0), 1.0);
    double s2 = sqrt((1.0 - hc) * (1.0 + hc));
    double q2 = atan2(s2, hc);
    double k1 = l2 + l3 * hc;
    double k2 = l3 * s2;
    double q1 = atan2(bb * k1 - a * k2, a * k1 + bb * k2);
    double q3;
    int i, inside = 1;
    enum fw_ik_code code;
    q1 += TWO_PI * rint((c1 - q1) * (1.0 / TWO_PI));
    q3 = phi - q1 - q2;
    q3 += TWO_PI * rint((c3 - q3) * (1.0 / TWO_PI));
    q[0] = q1;
    q[1] = q2;
    q[2] = q3;
    for (i = 0; i < 3; i++) {
        if (!(arm->qmin[i] - RANGE_TOL_RAD <= q[i] && q[i] <= arm->qmax[i] + RANGE_TOL_RAD)) {
            inside = 0;
        }
    }
    code = inside ? FW_IK_OK : FW_IK_OUTSIDE_RANGE;
    if (fabs(s2) < SINGULAR_SIN_TOL || r2 == 0.0) {
        code = FW_IK_SINGULAR;
    }
    if (!reach) {
        code = (isfinite(px) && isfinite(py) && isfinite(phi)) ? FW_IK_UNREACHABLE
                                                               : FW_IK_NON_FINITE;
    }
    return code;
}

int fw_crawl_leaves_range(const struct fw_arm *arm, const struct fw_crawl_spec *spec)
{
    int i;
    for (i = 0; i < 3; i++) {
        double amp = fabs(spec->amplitude_scale * spec->amplitude_rad[i]);
        double lo = spec->offset_rad[i] - amp, hi = spec->offset_rad[i] + amp;
        if (lo < arm->qmin[i] - RANGE_TOL_RAD || hi > arm->qmax[i] + RANGE_TOL_RAD) {
            return i;
        }
    }
    return -1;
}
