/* fw_e2e.c - see fw_e2e.h. */
#include "fw_e2e.h"

#include "fw_rx_table.h"

#define POLY 0x1Du
#define INIT 0xFFu
#define XOROUT 0xFFu

static uint8_t crc_byte(uint8_t crc, uint8_t b)
{
    int i;
    crc ^= b;
    for (i = 0; i < 8; i++) {
        unsigned shifted = (unsigned)crc << 1;
        crc = (uint8_t)((crc & 0x80u) ? (shifted ^ POLY) : shifted);
    }
    return crc;
}

uint8_t fw_e2e_crc(uint32_t id, const uint8_t *data, uint8_t len, int crc_at)
{
    uint8_t crc = INIT;
    int i;
    crc = crc_byte(crc, (uint8_t)(id & 0xFFu));
    crc = crc_byte(crc, (uint8_t)((id >> 8) & 0xFFu));
    for (i = 0; i < len; i++) {
        if (i != crc_at) {
            crc = crc_byte(crc, data[i]);
        }
    }
    return (uint8_t)(crc ^ XOROUT);
}

enum fw_rx_verdict fw_e2e_check(int index, const uint8_t *data, uint8_t len, int *last)
{
    const struct fw_rx_msg *m = &fw_rx_msgs[index];
    enum fw_rx_verdict bad = FW_RX_OK;
    int counter = -1;
    if (len != m->dlc) {
        bad = FW_RX_DLC;
    } else if (m->crc_byte >= 0 && fw_e2e_crc(m->id, data, len, m->crc_byte) != data[m->crc_byte]) {
        bad = FW_RX_CRC;
    } else if (!m->check(data, len, &counter)) {
        bad = FW_RX_RANGE;
    }
    if (bad != FW_RX_OK) {
        if (*last >= 0) { /* it took a counter slot: the next good frame is no skip */
            *last = (*last + 1) % 16;
        }
        return bad;
    }
    if (!m->has_counter || counter < 0) {
        return FW_RX_OK;
    }
    if (*last < 0) {
        *last = counter;
        return FW_RX_OK;
    }
    if (counter == *last) {
        return FW_RX_COUNTER_REPEATED;
    }
    if (counter != (*last + 1) % 16) {
        *last = counter;
        return FW_RX_COUNTER_SKIPPED;
    }
    *last = counter;
    return FW_RX_OK;
}
