/*
 * bench_fw.h - the lockstep interface between the crawl-trainer HIL bench and a firmware core.
 *
 * A firmware built as a shared library for the bench exports these five functions. The bench
 * loads the library (in a child process, so a crash cannot take the bench down), and for every
 * control period of bench time it:
 *
 *   1. hands over every frame that arrived on the bus since the last step, oldest first, with
 *      bench_fw_rx() (the time stamp is when the frame arrived, in bench microseconds);
 *   2. calls bench_fw_step(now_us) once;
 *   3. takes the frames the step queued with bench_fw_tx() until it returns 0, and puts them on
 *      the bus at now_us, in that order.
 *
 * Time is only what the bench passes in: a step must not read a clock, sleep, block, spawn
 * threads or do I/O. The same inputs must give the same outputs (the bench's CAN logs are
 * compared byte for byte across runs). Frames use the layout of Linux `struct can_frame`
 * (<linux/can.h>), so an adapter layer written for SocketCAN passes them through unchanged.
 * A firmware that latches its inputs at the start of a step (as a real control loop reads its
 * receive FIFO) may ignore the arrival time.
 *
 * A crash, a sanitizer report, an exit or a step that does not return ends the scenario as a
 * failure naming the cause; nothing the library does can take the bench down.
 *
 * Build: C99, `cc -std=c99 -fPIC -shared -I"$(bench include-dir)" ...`; for sanitizers add
 * `-fsanitize=address,undefined -fno-sanitize-recover=undefined -g` (the bench preloads the
 * AddressSanitizer runtime itself). Run: `bench run SCENARIO --firmware sil:PATH`.
 *
 * Include directory: `bench include-dir` prints it.
 */
#ifndef BENCH_FW_H
#define BENCH_FW_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define BENCH_FW_API_VERSION 1

/* Marks the five entry points as exported even from a library built with
   -fvisibility=hidden (the firmware's own symbols then stay private). */
#if defined(__GNUC__)
#define BENCH_FW_EXPORT __attribute__((visibility("default")))
#else
#define BENCH_FW_EXPORT
#endif

/* Flags in can_id, as in <linux/can.h>. */
#define BENCH_CAN_EFF_FLAG 0x80000000U /* extended (29-bit) frame format */
#define BENCH_CAN_RTR_FLAG 0x40000000U /* remote transmission request */
#define BENCH_CAN_ERR_FLAG 0x20000000U /* error frame */
#define BENCH_CAN_SFF_MASK 0x000007FFU
#define BENCH_CAN_EFF_MASK 0x1FFFFFFFU

/* The layout of Linux `struct can_frame` (16 bytes, data 8-byte aligned). */
struct bench_can_frame {
    uint32_t can_id; /* 11/29-bit id plus the flags above */
    uint8_t len;     /* payload length, 0..8 */
    uint8_t pad;
    uint8_t res0;
    uint8_t len8_dlc;
    uint8_t data[8] __attribute__((aligned(8)));
};

/* What the firmware tells the bench about itself (bench_fw_info). */
struct bench_fw_info {
    uint32_t api_version; /* BENCH_FW_API_VERSION */
    uint32_t period_us;   /* control period: bench_fw_step is called at every multiple */
    const char *name;     /* e.g. "example-c-firmware 1.0" */
    /* comma-separated features: passive_sync, passive_alternating, lateral_bend, active,
       rom, patient_setup (see bench.firmware.api.FEATURES) */
    const char *features;
};

/* Static facts about the firmware: called first (before bench_fw_init), so that the bench can
   check the API version before it runs any of the firmware's code. */
BENCH_FW_EXPORT const struct bench_fw_info *bench_fw_info(void);

/* Called once before any rx/step/tx; 0 on success, non-zero refuses to start. */
BENCH_FW_EXPORT int bench_fw_init(void);

/* A frame from the bus; now_us is when it arrived (bench time, microseconds). */
BENCH_FW_EXPORT void bench_fw_rx(const struct bench_can_frame *frame, uint64_t now_us);

/* One control step at bench time now_us (a multiple of period_us). */
BENCH_FW_EXPORT void bench_fw_step(uint64_t now_us);

/* The next frame the last step queued: 1 and *frame filled, or 0 when there is none left.
   The bench takes every frame a step queued before it steps again. */
BENCH_FW_EXPORT int bench_fw_tx(struct bench_can_frame *frame);

#ifdef __cplusplus
}
#endif

#endif /* BENCH_FW_H */
