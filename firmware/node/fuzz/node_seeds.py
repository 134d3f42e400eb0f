#!/usr/bin/env python3
"""Writes the seed corpus of the node_frames fuzz target (corpus/node_frames/).

    python3 firmware/node/fuzz/node_seeds.py

Each seed is a frame script (firmware/node/src/frame_script.rs): 6 configuration bytes,
then operations: 0 a raw frame, 1 a sync (flags: 1 reset, 2 flash, 4 end, tick step << 3,
32 timed, 64 repeated counter), 2 a detector frame (flags: 1 bank CD, 2 the other kind, 4 the
previous tick, 8 another node, 16 card fault; then a payload), 3 the clock moves on 3 k ms,
4 a local tick, 5 a lamp read-back, 6 one lock-step tick, 7 a burst of lock-step ticks. The seeds
are lock-step sessions that reach deep into the node, one per defect the rule set must catch
(a reset during green, syncs faster than steps, a bank-CD frame first, leaving a flash order)
and the old corpus's themes.
"""
import os

here = os.path.dirname(os.path.abspath(__file__))

# cfg: [method | (node - 1) << 4, detectors (0 presence, 1 counts, 2 pins) | 4 at boot |
#       8 max green | 16 read-back | heartbeat << 5, start-up flash | start-up all-red << 2 |
#       all-red << 4 | (yellow - 1) << 6, (period - 10) | (phi_min / 3) << 5,
#       1 field profile | period selector << 1, detector timeout | sync timeout << 4]
MARCHING, OPTIM, REQUEST, PHASE, PLATOON, CUT_OFF, NO_CORR = range(7)
B_WAITS, A_WAITS = 0xF8, 0x07


def tick(payload):
    return bytes([6, payload])


def ticks(n, payload):
    return tick(payload) * n


def sync(flags):
    return bytes([1, flags])


def detector(flags, payload):
    return bytes([2, flags, payload])


def clock(k):
    return bytes([3, k])


def local(pins):
    return bytes([4, pins])


def readback(bits):
    return bytes([5, bits])


def write(name, blob):
    d = os.path.join(here, "corpus", "node_frames")
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(blob)


counts = bytes([REQUEST, 1, 0x50, 0x29, 0, 0x22])  # sotl-request, counts, yellow 2, all-red 1

write("reset_during_green", counts + ticks(10, B_WAITS) + sync(1) + detector(0, A_WAITS) + ticks(30, A_WAITS))
write("syncs_faster_than_steps", counts + ticks(10, B_WAITS) + (sync(0) + tick(A_WAITS)) * 30)
write("bank_cd_first", counts + (sync(0) + detector(1, 0) + detector(0, B_WAITS)) * 30)
write("leaving_flash", counts + ticks(10, B_WAITS) + (sync(2) + detector(0, B_WAITS)) * 5 + ticks(20, B_WAITS))
write("startup_flash", bytes([PLATOON, 1, 0x1B, 0x49, 0, 0x22]) + ticks(60, B_WAITS))
write("field_profile", bytes([PHASE, 1, 0, 0, 1 | (9 << 1), 0x22]) + bytes([7, 0xF5]) * 20 + ticks(40, A_WAITS))
write("lockstep_loops", bytes([REQUEST, 0, 0, 0x29, 0, 0x22]) + b"".join(tick(0x10 if t % 3 else 0x90) for t in range(80)))
write("clock_steps", bytes([MARCHING, 1, 0x10, 0x49, 0, 0x22]) + b"".join(
    sync(8 * (t % 4)) + detector(0, B_WAITS) for t in range(60)))
write("timeouts_and_local", bytes([PLATOON | (2 << 4), 1, 0, 0x49, 0, 0x22]) + ticks(10, B_WAITS) + sync(0) + clock(20)
      + clock(255) + local(0) * 3 + ticks(5, B_WAITS))
write("readback_trip", bytes([MARCHING, 1 | 16, 0x2, 0x49, 0, 0x22]) + (tick(0) + readback(4 | (1 << 3))) * 12
      + readback(4 | (4 << 3)) + ticks(8, 0))
write("pins_standalone", bytes([NO_CORR, 2 | 4, 0x6, 0x49, 0, 0x22]) + b"".join(local(k) for k in range(30))
      + b"".join(sync(0) for _ in range(10)))
write("card_faults", bytes([PLATOON, 0, 0, 0x49, 0, 0x22]) + b"".join(
    sync(0) + detector(16 if t == 25 else 0, 0x10 if t % 2 else 0) for t in range(40)))
