"""The two CRCs of the serial frames: CRC-8 (polynomial 0x2F) and CRC-16/CCITT (0x1021).

Both are MSB first, without reflection or final XOR (CRC-8 table-driven here, CRC-16 by
:func:`binascii.crc_hqx`); the C firmware computes the same bit by bit
(``firmware_c/leg_core.c``), and the tests hold the two to each other and to published check
values. The CRC-8 is width 8, poly 0x2F, init 0xFF, refin false, refout false, xorout 0x00:
CRC-8/AUTOSAR without its final XOR (AUTOSAR has xorout 0xFF and check 0xDF), so its check
value, the CRC of the ASCII bytes "123456789", is 0xDF ^ 0xFF = 0x20 (0x3E is
CRC-8/OPENSAFETY's, the same polynomial from init 0x00). The CRC-16 is CRC-16/CCITT-FALSE
(poly 0x1021, init 0xFFFF, no reflection, xorout 0x0000), check 0x29B1.

- CRC-8, polynomial 0x2F (x⁸ + x⁵ + x³ + x² + x + 1): Hamming distance 4 up to 119 data bits
  (Koopman and Chakravarty, 2004), so any 1-3 flipped bits and any burst of up to 8 bits.
- CRC-16/CCITT, polynomial 0x1021: Hamming distance 4 up to 32 751 data bits, and every
  burst of up to 16 bits.
"""

from __future__ import annotations

import binascii

__all__ = ["crc8", "crc16"]


def _table(polynomial: int, width: int) -> tuple[int, ...]:
    top, mask = 1 << (width - 1), (1 << width) - 1
    table = []
    for byte in range(256):
        crc = byte << (width - 8)
        for _ in range(8):
            crc = ((crc << 1) ^ polynomial) & mask if crc & top else (crc << 1) & mask
        table.append(crc)
    return tuple(table)


_CRC8_TABLE = _table(0x2F, 8)


def crc8(data: bytes | bytearray | memoryview, initial: int = 0xFF) -> int:
    """CRC-8, polynomial 0x2F, MSB first, no reflection, no final XOR.

    Args:
        data: The bytes.
        initial: Register value before the first byte (0xFF so leading zeros count).
    """
    crc = initial
    table = _CRC8_TABLE
    for byte in data:
        crc = table[crc ^ byte]
    return crc


def crc16(data: bytes | bytearray | memoryview, initial: int = 0xFFFF) -> int:
    """CRC-16/CCITT: polynomial 0x1021, MSB first, no reflection, no final XOR.

    Args:
        data: The bytes.
        initial: Register value before the first byte (0xFFFF: CRC-16/CCITT-FALSE).
    """
    # binascii.crc_hqx is this CRC, computed in C: the parsers run it over every candidate.
    return binascii.crc_hqx(data, initial)
