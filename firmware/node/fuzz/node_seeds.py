#!/usr/bin/env python3
"""Writes the seed corpus of the node_frames fuzz target (corpus/node_frames/).

    python3 firmware/node/fuzz/node_seeds.py

Each seed: 4 configuration bytes, then operations (see fuzz_targets/node_frames.rs): op byte
0 + a frame record (u32 LE header: id, bit 29 seal = the target writes a valid CRC; DLC byte;
data), op 1 + 4k = the clock moves k * 7 ms and the node polls, op 2 = a local tick, op 3 + 4k =
a lamp read-back. The seeds are valid lock-step sessions (sync, then the node's detector frame,
every tick, alive counters in sequence), so the fuzzer starts from deep inside the node's logic.
"""
import os

here = os.path.dirname(os.path.abspath(__file__))
SEAL = 1 << 29


def record(can_id, data):
    return bytes([0]) + (can_id | SEAL).to_bytes(4, "little") + bytes([len(data)]) + data


def sync(counter, tick, reset=False, end=False, period_ms=0):
    b1 = (counter & 15) | (reset << 4) | (end << 6)
    return record(0x000, bytes([0, b1]) + tick.to_bytes(4, "little") + period_ms.to_bytes(2, "little"))


def counts(node, counter, tick, a=(0, 0, 0), b=(0, 0, 0)):
    def zone(z):
        return z[0] | (z[1] << 6) | (z[2] << 10)
    data = bytes([0, counter & 15]) + (tick & 0xFFFF).to_bytes(2, "little")
    data += zone(a).to_bytes(2, "little") + zone(b).to_bytes(2, "little")
    return record(0x180 + node, data)


def presence(node, counter, tick, bits=0, faults=0, card_fault=False):
    data = bytes([0, (counter & 15) | (card_fault << 4)]) + bits.to_bytes(2, "little")
    data += faults.to_bytes(2, "little") + (tick & 0xFFFF).to_bytes(2, "little")
    return record(0x200 + node, data)


def poll(k):
    return bytes([1 + 4 * k])


def local():
    return bytes([2])


def readback(k):
    return bytes([3 + 4 * k])


def write(name, blob):
    d = os.path.join(here, "corpus", "node_frames")
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(blob)


# cfg: [method code | (node - 1) << 4, detectors (0 presence, 1 counts, 2 pins) | 4 at boot |
#       8 max green | 16 read-back | heartbeat << 5, start-up flash | all-red << 2 | all-red
#       tick << 4 | yellow - 1 << 6, period - 10 | phi_min / 3 << 5]
PLATOON, REQUEST, CUT_OFF, MARCHING, NO_CORR = 4, 2, 5, 0, 6

s = bytes([PLATOON, 1, 0, 0x49])
for t in range(80):
    s += sync(t + 1, t) + counts(1, t + 1, t, a=(t % 5, t % 3, 0), b=(9, 1 if t % 7 else 0, t % 4))
write("lockstep_counts", s)

s = bytes([REQUEST, 0, 0, 0x29])
for t in range(80):
    bits = (1 << 4) if t % 3 == 0 else 0  # B's entry loop: a vehicle every third tick
    bits |= (1 << 7) if t % 5 == 1 else 0  # B's stop-line loop
    s += sync(t + 1, t) + presence(1, t + 1, t, bits=bits)
write("lockstep_loops", s)

s = bytes([CUT_OFF, 1, 0x5, 0x29])
for t in range(30):
    s += sync(t + 1, t, reset=(t == 12), end=(t == 29)) + counts(1, t + 1, t, a=(3, 1, 3), b=(6, 2, 5))
write("reset_and_end", s)

s = bytes([PLATOON | (2 << 4), 1, 0, 0x49])
for t in range(10):
    s += sync(t + 1, t) + counts(3, t + 1, t, b=(4, 0, 0))
s += sync(11, 10) + poll(10)  # the detector frame never comes: timeout
s += poll(50) + local() + local() + local()  # the master is gone: local mode
for t in range(40, 45):
    s += sync(12 + t - 40, t) + counts(3, 11 + t - 40, t, b=(4, 0, 0))  # back in lock-step
write("timeouts_and_local", s)

s = bytes([MARCHING, 1 | 16, 0x2, 0x49])
for t in range(12):
    s += sync(t + 1, t) + counts(1, t + 1, t) + readback(4 | (1 << 3))  # A green, B red
s += readback(4 | (4 << 3))  # both heads green: the monitor trips
for t in range(12, 20):
    s += sync(t + 1, t) + counts(1, t + 1, t)
write("readback_trip", s)

s = bytes([NO_CORR, 2 | 4, 0x6, 0x49])
for k in range(30):
    s += bytes([2 + 4 * (k % 64)])
for t in range(10):
    s += sync(t + 1, t)
write("pins_standalone", s)

s = bytes([PLATOON, 0, 0, 0x49])
for t in range(40):
    faults = (1 << 7) if 5 <= t < 20 else 0  # B's stop-line loop reported open
    s += sync(t + 1, t) + presence(1, t + 1, t, bits=(1 << 4) if t % 2 else 0, faults=faults, card_fault=(t == 25))
write("card_faults", s)
