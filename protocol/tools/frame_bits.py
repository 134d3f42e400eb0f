#!/usr/bin/env python3
"""Independent cross-check of sotl_protocol::bit_timing::frame_bits: the length of a classic CAN
data frame on the wire (stuff bits counted, inter-frame space included).

usage: frame_bits.py ID[x] HEXDATA ...   e.g.  frame_bits.py 105 2e20023412294001  12345678x 010203
"""
import sys


def crc15(bits):
    crc = 0
    for b in bits:
        nxt = b ^ ((crc >> 14) & 1)
        crc = (crc << 1) & 0x7FFF
        if nxt:
            crc ^= 0x4599
    return crc


def bits_of(value, width):
    return [(value >> i) & 1 for i in range(width - 1, -1, -1)]


def frame_bits(can_id, extended, data):
    b = [0]
    if extended:
        b += bits_of(can_id >> 18, 11) + [1, 1] + bits_of(can_id & 0x3FFFF, 18) + [0, 0, 0]
    else:
        b += bits_of(can_id, 11) + [0, 0, 0]
    b += bits_of(len(data), 4)
    for byte in data:
        b += bits_of(byte, 8)
    b += bits_of(crc15(b), 15)
    # Stuff: after five equal bits insert the complement (it counts toward the next run).
    out = []
    run, last = 0, None
    for bit in b:
        out.append(bit)
        run = run + 1 if bit == last else 1
        last = bit
        if run == 5:
            out.append(1 - bit)
            last, run = 1 - bit, 1
    return len(out) + 13


if __name__ == "__main__":
    args = sys.argv[1:]
    for i in range(0, len(args), 2):
        ident, data = args[i], bytes.fromhex(args[i + 1]) if i + 1 < len(args) else b""
        ext = ident.endswith("x")
        print(frame_bits(int(ident.rstrip("x"), 16), ext, data))
