"""CRC-8 SAE J1850 (AUTOSAR ``Crc_CalculateCRC8``) and the end-to-end CRC of the trainer protocol.

Parameters: width 8, polynomial 0x1D, initial value 0xFF, final XOR 0xFF, input and output not
reflected (check value of ``b"123456789"``: 0x4B).

The protected data of a frame, in this order:

1. the frame id low byte ``id & 0xFF``,
2. the frame id high byte ``(id >> 8) & 0xFF`` (for 11-bit ids: bits 8-10, upper bits zero),
3. every payload byte from 0 to DLC-1 except the CRC byte itself.

So a frame received under the wrong id, or with any payload bit flipped, fails the check.
"""

from __future__ import annotations

POLY = 0x1D
INIT = 0xFF
XOROUT = 0xFF


def _table() -> tuple[int, ...]:
    out = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ POLY) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        out.append(crc)
    return tuple(out)


TABLE = _table()


def crc8_j1850(data: bytes | bytearray, init: int = INIT) -> int:
    """CRC-8 SAE J1850 of ``data`` (final XOR applied)."""
    crc = init
    table = TABLE
    for b in data:
        crc = table[crc ^ b]
    return crc ^ XOROUT


def e2e_crc(frame_id: int, payload: bytes | bytearray, crc_byte: int) -> int:
    """The protocol's CRC of a frame: id low byte, id high byte, payload without ``crc_byte``."""
    table = TABLE
    crc = table[INIT ^ (frame_id & 0xFF)]
    crc = table[crc ^ ((frame_id >> 8) & 0xFF)]
    if 0 <= crc_byte < len(payload):  # the bytes before and after the CRC byte
        for b in payload[:crc_byte]:
            crc = table[crc ^ b]
        for b in payload[crc_byte + 1 :]:
            crc = table[crc ^ b]
        return crc ^ XOROUT
    for b in payload:  # a CRC byte outside the payload protects all of it
        crc = table[crc ^ b]
    return crc ^ XOROUT
