/*
 * fw_math.h - small numeric helpers with exactly defined results.
 *
 * The trainer's executable specification (the bench's reference controller) is written in
 * Python. To follow it to the last bit, the few operations whose C spelling would round
 * differently are named here: a power that is always the C library's pow() (a compiler turns
 * pow(x, 2.0) into x * x, which rounds differently from pow in about one case in a thousand),
 * floor division and modulo with Python's float semantics, and min/max that keep the first
 * argument when the comparison fails (NaN stays NaN, as in Python).
 */
#ifndef FW_MATH_H
#define FW_MATH_H

/* pi to double precision (math.pi; <math.h>'s M_PI is not C99) */
#define FW_PI 3.141592653589793

/* pow(x, y) from the C library, never folded by the compiler (in its own translation unit). */
double fw_pow(double x, double y);

/* Python's x // y and x % y for doubles. */
double fw_floordiv(double x, double y);
double fw_mod(double x, double y);

/* Python's max(a, b) and min(a, b): b only when it compares greater (less). */
static inline double fw_max(double a, double b) { return b > a ? b : a; }
static inline double fw_min(double a, double b) { return b < a ? b : a; }

/* Python's int(x) of a finite double that fits (truncation toward zero). */
static inline long fw_trunc_long(double x) { return (long)x; }

/* The quintic step s(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1] (u clamped) and its derivatives. */
void fw_quintic_step(double u, double *s, double *ds, double *dds);

/* The integral of s from 0 to u (u in [0, 1]): 2.5u^4 - 3u^5 + u^6. */
double fw_quintic_integral(double u);

/* A stop to rest in dur whose deceleration rises over rise, holds and falls over rise: at t
 * after its start the share of v0 left and the distance gone in units of v0 * 1 s. */
void fw_stop_ramp(double t, double dur, double rise, double *share, double *distance);

/* Shortest quintic-step duration for a distance within a speed and an acceleration limit. */
double fw_quintic_move_time(double distance, double max_speed, double max_accel);

#endif /* FW_MATH_H */
