/*
 * fw_kin.h - the planar arm chain of the trainer: eq. 4 crawl, forward kinematics, the
 * closed-form inverse kinematics and joint velocities (one pose at a time, in doubles).
 *
 * The chain frame P: origin at the abdominal support pivot, x headward, y towards the floor.
 * Joint angles q = (shoulder, elbow, wrist); a handle pose is (px, py, phi).
 */
#ifndef FW_KIN_H
#define FW_KIN_H

enum { FW_SHOULDER = 0, FW_ELBOW = 1, FW_WRIST = 2 };

/* IK results, by priority: non-finite input > unreachable > singular > outside range. */
enum fw_ik_code {
    FW_IK_OK = 0,
    FW_IK_UNREACHABLE = 1,
    FW_IK_SINGULAR = 2,
    FW_IK_OUTSIDE_RANGE = 3,
    FW_IK_NON_FINITE = 4
};

struct fw_arm {
    double l1, l2, l3, l4; /* abdomen-shoulder, upper arm, forearm, wrist-grip (m) */
    double qmin[3], qmax[3];
};

/* The eq. 4 crawl's form: q_i = offset_i + scale * sign_i * amp_i * wave_i(2 pi t / period_i). */
struct fw_crawl_spec {
    double period_s[3];
    double amplitude_rad[3];
    double sign[3];
    int is_cos[3];
    double offset_rad[3];
    double amplitude_scale;
};

/* Joint angles, velocities and accelerations of the crawl at time t (speed scale 1), with a
   phase offset of the fundamental (the longest period). */
void fw_crawl(const struct fw_crawl_spec *spec, double t, double phase_rad, double q[3],
              double qd[3], double qdd[3]);

/* Handle pose for joint angles q. */
void fw_fk(const struct fw_arm *arm, const double q[3], double pose[3]);

/* Handle velocity J(q) qd. */
void fw_handle_velocity(const struct fw_arm *arm, const double q[3], const double qd[3],
                        double v[3]);

/* Joint velocities qd with J(q) qd = v; 0 at an exact singularity (qd untouched), else 1. */
int fw_joint_velocity(const struct fw_arm *arm, const double q[3], const double v[3],
                      double qd[3]);

/* Joint angles for a handle pose on the elbow-up branch (q2 >= 0); q1 and q3 in the 2 pi
   window centred on their range. q holds the best configuration found even when not ok. */
enum fw_ik_code fw_ik(const struct fw_arm *arm, const double pose[3], double q[3]);

/* A range of the crawl at this amplitude scale outside the arm's ranges: the joint (0..2), or
   -1 when the whole cycle fits. */
int fw_crawl_leaves_range(const struct fw_arm *arm, const struct fw_crawl_spec *spec);

#endif /* FW_KIN_H */
