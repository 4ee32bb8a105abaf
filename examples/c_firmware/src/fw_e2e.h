/*
 * fw_e2e.h - end-to-end protection of the trainer protocol (bench/canbus/README.md).
 *
 * CRC-8 SAE J1850 (AUTOSAR Crc_CalculateCRC8: poly 0x1D, init 0xFF, xorout 0xFF, not
 * reflected) over the id low byte, the id high byte and the payload without the CRC byte; a
 * 4-bit rolling counter, +1 mod 16 per transmission. A receiver rejects a wrong length, a bad
 * CRC, a value outside the DBC range, and a repeated (stale) or skipped (lost frames) counter;
 * a frame that failed another check still used one counter value.
 */
#ifndef FW_E2E_H
#define FW_E2E_H

#include <stdint.h>

/* The protocol's CRC of a frame; crc_byte is the payload byte that holds it. */
uint8_t fw_e2e_crc(uint32_t id, const uint8_t *data, uint8_t len, int crc_byte);

enum fw_rx_verdict {
    FW_RX_OK = 0,
    FW_RX_DLC,
    FW_RX_CRC,
    FW_RX_RANGE,
    FW_RX_COUNTER_REPEATED,
    FW_RX_COUNTER_SKIPPED
};

/* The receive checks of message `index` (fw_rx_table.h) against the last counter seen
   (*last, -1: none yet), which they update. */
enum fw_rx_verdict fw_e2e_check(int index, const uint8_t *data, uint8_t len, int *last);

#endif /* FW_E2E_H */
