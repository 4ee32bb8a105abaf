/*
 * adapter_bench.c - the core on the bench's virtual clock: bench_fw.h over fw_core.h.
 *
 * Built with the core into libtrainer_fw.so and loaded by `bench run --firmware sil:PATH`.
 * The bench passes every frame in Linux struct can_frame layout and the time of each step;
 * this adapter only converts frames and forwards calls, so what the bench tests is the core
 * that ships.
 */
#include "bench_fw.h"
#include "fw_core.h"
#include "fw_params.h"

static struct fw the_fw;

static const struct bench_fw_info info = {
    BENCH_FW_API_VERSION,
    FW_PERIOD_US,
    "crawl-trainer example C firmware 1.0",
    FW_FEATURES,
};

int bench_fw_init(void)
{
    return fw_init(&the_fw);
}

const struct bench_fw_info *bench_fw_info(void)
{
    return &info;
}

void bench_fw_rx(const struct bench_can_frame *frame, uint64_t now_us)
{
    struct fw_frame f;
    uint32_t id = frame->can_id;
    unsigned i;
    (void)now_us; /* the core latches its inputs at the start of the next step */
    f.flags = 0;
    if (id & BENCH_CAN_EFF_FLAG) {
        f.flags |= FW_FRAME_EXTENDED;
    }
    if (id & BENCH_CAN_RTR_FLAG) {
        f.flags |= FW_FRAME_REMOTE;
    }
    if (id & BENCH_CAN_ERR_FLAG) {
        f.flags |= FW_FRAME_ERROR;
    }
    f.id = id & ((id & BENCH_CAN_EFF_FLAG) ? BENCH_CAN_EFF_MASK : BENCH_CAN_SFF_MASK);
    f.len = frame->len > 8 ? 8 : frame->len;
    for (i = 0; i < 8; i++) {
        f.data[i] = i < f.len ? frame->data[i] : 0;
    }
    fw_rx(&the_fw, &f);
}

void bench_fw_step(uint64_t now_us)
{
    fw_step(&the_fw, now_us);
}

int bench_fw_tx(struct bench_can_frame *frame)
{
    struct fw_frame f;
    unsigned i;
    if (!fw_tx(&the_fw, &f)) {
        return 0;
    }
    frame->can_id = f.id | ((f.flags & FW_FRAME_EXTENDED) ? BENCH_CAN_EFF_FLAG : 0u);
    frame->len = f.len;
    frame->pad = frame->res0 = frame->len8_dlc = 0;
    for (i = 0; i < 8; i++) {
        frame->data[i] = i < f.len ? f.data[i] : 0;
    }
    return 1;
}
