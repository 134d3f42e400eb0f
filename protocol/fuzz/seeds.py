#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets from a candump -L log of encoder output.

    cargo run -p sotl-protocol --example candump_log -- --ticks 12 --nodes 5 --seed 3 --out /tmp/seed.log
    python3 protocol/fuzz/seeds.py /tmp/seed.log

Record format (see src/lib.rs): u32 LE header (id, bit 31 extended, bit 30 remote, bit 29 seal),
one DLC byte, the data.
"""
import os
import re
import sys

here = os.path.dirname(os.path.abspath(__file__))
LINE = re.compile(r"^\(\S+\)\s+\S+\s+([0-9A-F]{3})#([0-9A-F]*)$")


def record(can_id, data, seal=False, remote=False):
    header = can_id | (1 << 29 if seal else 0) | (1 << 30 if remote else 0)
    return header.to_bytes(4, "little") + bytes([len(data)]) + (b"" if remote else data)


def slcan(can_id, data):
    return b"t%03X%d%s\r" % (can_id, len(data), data.hex().upper().encode())


def write(target, name, blob):
    d = os.path.join(here, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(blob)


frames = []
for line in open(sys.argv[1]):
    m = LINE.match(line.strip())
    if m:
        frames.append((int(m[1], 16), bytes.fromhex(m[2])))

# message_parse: one valid frame of each function, a bad CRC, a short frame, a remote, an extended id.
seen = set()
for can_id, data in frames:
    fn = can_id >> 7
    if fn not in seen:
        seen.add(fn)
        write("message_parse", f"function{fn}", record(can_id, data))
lamp = next((i, d) for i, d in frames if i >> 7 == 2)
write("message_parse", "bad_crc", record(lamp[0], bytes([lamp[1][0] ^ 1]) + lamp[1][1:]))
write("message_parse", "short", record(lamp[0], lamp[1][:5]))
write("message_parse", "remote", record(lamp[0], lamp[1], remote=True))
write("message_parse", "extended", (lamp[0] | 1 << 31).to_bytes(4, "little") + bytes([8]) + lamp[1])
write("message_parse", "sealed_reserved_bits", record(lamp[0], lamp[1][:1] + bytes([lamp[1][1] | 0xC0]) + lamp[1][2:], seal=True))
# The paged site frames (node 5 of the log is a site): an undefined aspect code (15) with a valid
# CRC, and the page index and last flag of a detector page turned to page 3, last.
site_lamp = next((i, d) for i, d in frames if i >> 7 == 6)
write("message_parse", "site_undefined_aspect", record(site_lamp[0], site_lamp[1][:2] + bytes([site_lamp[1][2] | 0xF0]) + site_lamp[1][3:], seal=True))
site_det = next((i, d) for i, d in frames if i >> 7 == 7)
write("message_parse", "site_last_page", record(site_det[0], site_det[1][:1] + bytes([site_det[1][1] | 0x70]) + site_det[1][2:], seal=True))

# e2e_receiver: config byte, then sequences.
node1 = [(i, d) for i, d in frames if i & 0x7F in (0, 1)]
write("e2e_receiver", "in_sequence", bytes([2]) + b"".join(record(i, d) for i, d in node1))
rep = node1[:6] + node1[5:6] + node1[6:12]
write("e2e_receiver", "repeated", bytes([2]) + b"".join(record(i, d) for i, d in rep))
jump = node1[:4] + node1[12:20]
write("e2e_receiver", "jump", bytes([1]) + b"".join(record(i, d) for i, d in jump))
site_pages = [(i, d) for i, d in frames if i in (0x000, 0x305, 0x385)]
write("e2e_receiver", "site_pages", bytes([3]) + b"".join(record(i, d) for i, d in site_pages))
mixed = frames[:40]
write("e2e_receiver", "whole_bus", bytes([3]) + b"".join(record(i, d) for i, d in mixed))

# slcan_decoder: adapter set-up and traffic, garbage, overlong line, timestamps.
traffic = b"".join(slcan(i, d) for i, d in frames[:30])
write("slcan_decoder", "session", b"C\rS6\rO\r" + traffic + b"C\r")
write("slcan_decoder", "garbage", b"\xff\x00junk? 12" + slcan(*frames[0]) + b"t1\x07" + slcan(*frames[1]))
write("slcan_decoder", "overlong", b"9" * 40 + b"\r" + slcan(*frames[2]))
write("slcan_decoder", "replies", b"\r\x07z\rZ\rZ1\rV\rT1ABCDEF08" + b"00" * 8 + b"EA5F\rr1238\rR1FFFFFFF0\r")
print(f"seeds from {len(frames)} frames")
