/*
 * adapter_socketcan.c - the core as a Linux process on a SocketCAN interface, on the wall clock.
 *
 *     trainer_fw IFNAME [--duration SECONDS]
 *
 * One control step per period of CLOCK_MONOTONIC: read every frame waiting on the raw socket,
 * step the core at the period's scheduled time, write the frames it queued. A late step runs at
 * once; periods missed altogether are skipped rather than run in a burst. SIGINT or SIGTERM
 * end the loop; the last line printed is the controller's state. Run it against the bench with
 *
 *     bench run SCENARIO --firmware external --clock realtime --bus socketcan:vcan0
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <net/if.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic" /* <linux/can.h> uses unnamed unions (C11) */
#endif
#include <linux/can.h>
#include <linux/can/raw.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "fw_core.h"
#include "fw_params.h"

static volatile sig_atomic_t stop_requested = 0;
static struct fw the_fw;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static int64_t ns_of(const struct timespec *t)
{
    return (int64_t)t->tv_sec * 1000000000 + t->tv_nsec;
}

static struct timespec timespec_of(int64_t ns)
{
    struct timespec t;
    t.tv_sec = (time_t)(ns / 1000000000);
    t.tv_nsec = (long)(ns % 1000000000);
    return t;
}

static int open_can(const char *ifname)
{
    struct sockaddr_can addr;
    unsigned idx = if_nametoindex(ifname);
    int s;
    if (idx == 0) {
        fprintf(stderr, "trainer_fw: no network interface '%s': %s\n", ifname, strerror(errno));
        return -1;
    }
    s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (s < 0) {
        fprintf(stderr, "trainer_fw: cannot open a CAN socket: %s\n", strerror(errno));
        return -1;
    }
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)idx;
    if (bind(s, (struct sockaddr *)&addr, sizeof addr) < 0) {
        fprintf(stderr, "trainer_fw: cannot bind to '%s': %s\n", ifname, strerror(errno));
        close(s);
        return -1;
    }
    return s;
}

static void receive_all(int s)
{
    struct can_frame cf;
    for (;;) {
        ssize_t n = recv(s, &cf, sizeof cf, MSG_DONTWAIT);
        struct fw_frame f;
        if (n != (ssize_t)sizeof cf) {
            return; /* nothing more waiting (EAGAIN), or an error: try again next period */
        }
        f.flags = 0;
        if (cf.can_id & CAN_EFF_FLAG) {
            f.flags |= FW_FRAME_EXTENDED;
        }
        if (cf.can_id & CAN_RTR_FLAG) {
            f.flags |= FW_FRAME_REMOTE;
        }
        if (cf.can_id & CAN_ERR_FLAG) {
            f.flags |= FW_FRAME_ERROR;
        }
        f.id = cf.can_id & ((cf.can_id & CAN_EFF_FLAG) ? CAN_EFF_MASK : CAN_SFF_MASK);
        f.len = cf.can_dlc > 8 ? 8 : cf.can_dlc;
        memcpy(f.data, cf.data, 8);
        fw_rx(&the_fw, &f);
    }
}

static unsigned long send_all(int s)
{
    struct fw_frame f;
    unsigned long failed = 0;
    while (fw_tx(&the_fw, &f)) {
        struct can_frame cf;
        memset(&cf, 0, sizeof cf);
        cf.can_id = f.id | ((f.flags & FW_FRAME_EXTENDED) ? CAN_EFF_FLAG : 0u);
        cf.can_dlc = f.len;
        memcpy(cf.data, f.data, f.len);
        if (write(s, &cf, sizeof cf) != (ssize_t)sizeof cf) {
            failed++; /* a full transmit queue (nobody on the bus): the frame is lost */
        }
    }
    return failed;
}

static void usage(void)
{
    fprintf(stderr, "usage: trainer_fw IFNAME [--duration SECONDS]\n");
}

int main(int argc, char **argv)
{
    const int64_t period_ns = (int64_t)FW_PERIOD_US * 1000;
    double duration_s = -1.0;
    unsigned long lost = 0;
    struct sigaction sa;
    struct timespec now_ts;
    int64_t start_ns, k = 0;
    int s, i;
    if (argc < 2) {
        usage();
        return 2;
    }
    for (i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--duration") == 0 && i + 1 < argc) {
            char *end;
            duration_s = strtod(argv[++i], &end);
            if (*end != '\0' || !(duration_s >= 0)) {
                fprintf(stderr, "trainer_fw: --duration %s: expected seconds >= 0\n", argv[i]);
                return 2;
            }
        } else {
            usage();
            return 2;
        }
    }
    s = open_can(argv[1]);
    if (s < 0) {
        return 1;
    }
    if (fw_init(&the_fw) != 0) {
        fprintf(stderr, "trainer_fw: the core refused to start\n");
        close(s);
        return 1;
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    printf("trainer_fw on %s, period %d us\n", argv[1], FW_PERIOD_US);
    fflush(stdout);
    clock_gettime(CLOCK_MONOTONIC, &now_ts);
    start_ns = ns_of(&now_ts);
    while (!stop_requested) {
        int64_t due = start_ns + k * period_ns, late;
        struct timespec due_ts = timespec_of(due);
        if (duration_s >= 0 && (double)k * FW_PERIOD_S >= duration_s) {
            break;
        }
        if (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due_ts, NULL) == EINTR) {
            continue;
        }
        receive_all(s);
        fw_step(&the_fw, (uint64_t)(k * FW_PERIOD_US));
        lost += send_all(s);
        clock_gettime(CLOCK_MONOTONIC, &now_ts);
        late = ns_of(&now_ts) - due;
        k += 1 + (late > period_ns ? late / period_ns : 0); /* skip what was missed */
    }
    close(s);
    printf("trainer_fw: stopped in state %d (fault %d), %lu frames in, %lu rejected, "
           "%lu out, %lu not sent\n",
           (int)the_fw.sm.state, (int)the_fw.sm.fault, the_fw.counters.rx_frames,
           the_fw.counters.rx_rejected, the_fw.counters.tx_frames, lost);
    return 0;
}
