/* A tiny C "firmware" for the C mutation tests: a speed clamp, a difference, a guard and a
 * counter with a switch (whose case labels must stay constant). */
#include <math.h>
#include <stdint.h>

#include "bench_fw.h"

#define LIMIT 100

static int counter;
static const int table[4] = {1, 2, 3, 4};

int clamp_speed(int v) {
    if (v > LIMIT) {
        return LIMIT;
    }
    return v < 0 ? 0 : v;
}

int diff(int a, int b) { return a - b; }

int both(int a, int b) { return a > 0 && b > 0; }

void tick(void) {
    counter++;
    switch (counter) {
    case 3:
        counter = 10;
        break;
    default:
        break;
    }
}

int get_counter(void) { return counter + table[0] - 1; }

double lower(double a, double b) { return fmin(a, b); }
