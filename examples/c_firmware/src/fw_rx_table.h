/*
 * fw_rx_table.h - what the receiver checks of each message before it believes a frame.
 *
 * The table is generated at build time from the DBC (tools/gen_config.py -> fw_rx_table.c), on
 * top of the cantools-generated codec: the length, the CRC byte, whether the message carries a
 * rolling counter, and a check that unpacks the payload and tests every signal's range.
 */
#ifndef FW_RX_TABLE_H
#define FW_RX_TABLE_H

#include <stdint.h>

struct fw_rx_msg {
    uint32_t id;
    uint8_t dlc;
    int8_t crc_byte;     /* the CRC-8 byte, or -1 for a message without one */
    uint8_t has_counter; /* 1: a 4-bit rolling counter */
    /* 1 when every signal is inside its DBC range; the counter (or -1) into *counter */
    int (*check)(const uint8_t *data, uint8_t len, int *counter);
    const char *name;
};

extern const struct fw_rx_msg fw_rx_msgs[];
extern const int fw_rx_msg_count;

/* The index of a frame id in fw_rx_msgs, or -1 for an id the DBC does not know. */
int fw_rx_index(uint32_t id);

#endif /* FW_RX_TABLE_H */
