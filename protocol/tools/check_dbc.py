#!/usr/bin/env python3
"""Decode a candump -L log with sotl.dbc through python cantools, and check it.

    python3 protocol/tools/check_dbc.py LOG [--dbc sotl.dbc] [--expect FILE] [--quiet] [--allow-bad]

Every line of LOG ("(ts) iface ID#DATA", as `candump -L` and the simulator's --candump write)
is looked up in the DBC by its exact id, as any stock tool does (sotl.dbc lists every
node-addressed message at every node, as Name_N; the node is id & 0x7F and must match the
name's suffix), decoded by cantools and printed as one readable line. E2E-protected frames (those
with a CRC signal) are checked with an independent CRC-8/AUTOSAR over data id 0x1000|id
(little-endian) and bytes 1..7. With --expect (written by
`cargo run -p sotl-protocol --example candump_log -- --expect FILE`, or by any tool printing
"ID#DATA Name node=N Sig=value ..."), every frame's cantools values must equal the expected
ones. Exit status 1 on an unknown id, a frame cantools cannot decode, a CRC mismatch (unless
--allow-bad) or a disagreement.
"""
import argparse
import os
import re
import sys

import cantools

NODE_SUFFIX = re.compile(r"_(\d+)$")
LINE = re.compile(r"^\((?P<ts>[0-9.]+)\)\s+(?P<iface>\S+)\s+(?P<id>[0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(?P<data>R[0-9]?|[0-9A-Fa-f]*)\s*$")


def crc8_autosar(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x2F) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def e2e_ok(can_id, data):
    data_id = 0x1000 | can_id
    return len(data) == 8 and crc8_autosar(bytes([data_id & 0xFF, data_id >> 8]) + data[1:]) == data[0]


def load_expect(path):
    expect = {}
    order = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            fields = line.split()
            if not fields:
                continue
            key = fields[0].upper()
            sigs = dict(kv.split("=", 1) for kv in fields[3:])
            order.append((key, fields[1], {k: int(v) for k, v in sigs.items()}))
    return order


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", help="candump -L log ('-' for stdin)")
    ap.add_argument("--dbc", default=os.path.join(here, "..", "sotl.dbc"))
    ap.add_argument("--expect", help="expected signal values, one line per frame, in log order")
    ap.add_argument("--quiet", action="store_true", help="print only the summary")
    ap.add_argument("--allow-bad", action="store_true", help="report CRC mismatches without failing")
    args = ap.parse_args()

    db = cantools.database.load_file(args.dbc, strict=True)
    expect = load_expect(args.expect) if args.expect else None
    src = sys.stdin if args.log == "-" else open(args.log)
    frames = unknown = undecodable = bad_crc = mismatches = 0
    for lineno, line in enumerate(src, 1):
        if not line.strip():
            continue
        m = LINE.match(line)
        if not m:
            print(f"line {lineno}: not a candump -L line: {line.rstrip()}", file=sys.stderr)
            undecodable += 1
            continue
        can_id = int(m["id"], 16)
        extended = len(m["id"]) == 8
        text = m["data"]
        frames += 1
        if text.startswith("R") or extended:
            print(f"line {lineno}: {m['id']}: not a catalogue frame (remote or extended)", file=sys.stderr)
            unknown += 1
            continue
        data = bytes.fromhex(text)
        try:
            msg = db.get_message_by_frame_id(can_id)
        except KeyError:
            print(f"line {lineno}: unknown id {can_id:03X}", file=sys.stderr)
            unknown += 1
            continue
        try:
            raw = msg.decode(data, decode_choices=False, scaling=False)
            shown = msg.decode(data, decode_choices=True)
        except Exception as e:  # cantools raises several types on bad payloads
            print(f"line {lineno}: {msg.name}: cannot decode {text}: {e}", file=sys.stderr)
            undecodable += 1
            continue
        node = can_id & 0x7F
        suffix = NODE_SUFFIX.search(msg.name)
        name = msg.name[: suffix.start()] if suffix else msg.name
        if (int(suffix.group(1)) if suffix else 0) != node:
            print(f"line {lineno}: {msg.name} at id {can_id:03X}: the name's node is not the id's", file=sys.stderr)
            undecodable += 1
            continue
        crc_note = ""
        if "CRC" in raw:
            if not e2e_ok(can_id, data):
                bad_crc += 1
                crc_note = " E2E-CRC-MISMATCH"
                print(f"line {lineno}: {msg.name} node {node}: E2E CRC mismatch", file=sys.stderr)
        if not args.quiet:
            sigs = " ".join(f"{k}={v}" for k, v in shown.items())
            print(f"({m['ts']}) {m['iface']} {can_id:03X} {name} node={node} {sigs}{crc_note}")
        if expect is not None:
            i = frames - 1
            if i >= len(expect):
                print(f"line {lineno}: more frames than expected lines", file=sys.stderr)
                mismatches += 1
                continue
            key, want_name, want = expect[i]
            got = {k: int(v) for k, v in raw.items()}
            here_key = f"{can_id:03X}#{text.upper()}"
            if key != here_key or want_name != name or got != want:
                mismatches += 1
                print(f"line {lineno}: {msg.name}: cantools {got} != expected {want_name} {want} ({key})", file=sys.stderr)
    if expect is not None and frames != len(expect):
        print(f"{frames} frames in the log, {len(expect)} expected", file=sys.stderr)
        mismatches += 1
    print(
        f"check_dbc: {frames} frames, {unknown} unknown id, {undecodable} undecodable, "
        f"{bad_crc} E2E CRC mismatches, {mismatches} disagreements with --expect",
        file=sys.stderr,
    )
    failed = unknown or undecodable or mismatches or (bad_crc and not args.allow_bad)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
