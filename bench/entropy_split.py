#!/usr/bin/env python3
"""Where an mpca file's entropy-coded bytes go: for each chunk of quantized
arrays, the bytes of its rANS frequency tables, of its raw extra bits, of
its rANS streams, and of its zstd-coded arrays (spec/mpca_format.md,
sections 3, 3.1 and 4.9). A hand tool for choosing the next coding tool:
the tables are what per-array adaptive or parametric models would save.

    python3 bench/entropy_split.py FILE.mpca [...]

Reads version 1, 2, 4, 5, 6, 7 and 8 files (not version 3's windows). Only the
Python standard library is used.
"""
import struct
import sys

CONTEXTS = {0: 1, 1: 7, 2: 21}
counts = {"own": 0, "reused": 0}  # width-8 arrays with their own tables, and reusing an earlier's
ARRAY_CHUNKS = ("ALGN", "PART", "MEAN", "BASE", "COEF", "PALN")


def split_array(payload, at):
    """One quantized array at `at`: (next offset, table, raw, stream, zstd bytes)."""
    runs = struct.unpack_from("<I", payload, at)[0]
    at += 8 + 4 * runs
    width = payload[at + 1]
    size = struct.unpack_from("<I", payload, at + 2)[0]
    at += 6
    packed = payload[at:at + size]
    if width != 8:
        return at + size, 0, 0, 0, size
    q = 1
    if packed[0] == 3:  # version 7: an earlier array's tables, by one byte
        q = 2
        counts["reused"] += 1
        return at + size, q, *raw_and_stream(packed, q, size)
    counts["own"] += 1
    for _ in range(CONTEXTS[packed[0]]):
        used = packed[q]
        q += 1
        if used == 255:  # shares the previous context's table
            continue
        for _ in range(used):
            q += 2 if packed[q] >= 128 else 1
    return at + size, q, *raw_and_stream(packed, q, size)


def raw_and_stream(packed, table, size):
    raw = struct.unpack_from("<I", packed, table)[0]
    return raw, size - table - 4 - raw, 0


def split_file(path):
    try:
        data = open(path, "rb").read()
    except OSError as e:
        raise SystemExit(f"{path}: {e.strerror}")
    if data[:8] != b"\x89MPCA\r\n\x1a" or len(data) < 12:
        raise SystemExit(f"{path}: not an mpca file")
    try:
        return split_chunks(data)
    except ValueError as e:
        raise SystemExit(f"{path}: {e}")
    except (struct.error, IndexError, KeyError):
        raise SystemExit(f"{path}: damaged (an array runs past its chunk); check it with mpca-info")


def split_chunks(data):
    major = struct.unpack_from("<H", data, 8)[0]
    if major == 3:
        raise ValueError("version 3 (windows) is not read by this tool")
    at, rows = 12, {}
    while at + 9 <= len(data):
        kind = data[at:at + 4].decode("latin-1")
        length = struct.unpack_from("<I", data, at + 4)[0]
        if at + 9 + length + 4 > len(data):
            raise ValueError(f"truncated: chunk {kind} runs past the end of the file")
        payload = data[at + 9:at + 9 + length]
        if kind in ARRAY_CHUNKS:
            o = 4 + 9 * struct.unpack_from("<I", payload, 0)[0] if kind == "PART" else 0
            sums = [0, 0, 0, 0]
            while o < len(payload):
                if kind == "PALN" and major >= 6:
                    o += 6  # the map reference (section 4.9)
                o, *parts = split_array(payload, o)
                sums = [a + b for a, b in zip(sums, parts)]
            rows[kind] = sums
        at += 9 + length + 4
    return len(data), major, rows


def main():
    if len(sys.argv) < 2:
        print(__doc__.strip())
        return 2
    for path in sys.argv[1:]:
        size, major, rows = split_file(path)
        print(f"{path}: {size} bytes, version {major}.0")
        print("| chunk | tables | raw bits | rANS streams | zstd arrays |")
        print("|---|---:|---:|---:|---:|")
        for kind, (t, r, s, z) in rows.items():
            print(f"| {kind} | {t} | {r} | {s} | {z} |")
        tables = sum(v[0] for v in rows.values())
        print(f"\nFrequency tables: {tables} bytes, {100.0 * tables / size:.1f} % of the file; "
              f"{counts['own']} rANS arrays with their own, {counts['reused']} reusing an earlier array's.\n")
        counts.update(own=0, reused=0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
