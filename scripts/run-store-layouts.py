#!/usr/bin/env python3
"""Bytes per sample of the two candidate sample layouts of the run store (docs/run-store.md): a BLOB of six
doubles per frame against a REAL column per channel, for the frames of bench/bench_run_store.cpp (6 counts
channels near mid-scale of a 10-bit ADC, 10 kHz). Python's sqlite3 module; the files are VACUUMed so that
only the layout differs. Run: python3 scripts/run-store-layouts.py [N]"""
import os
import sqlite3
import struct
import sys
import tempfile

MASK = 2**64 - 1


def frames(n):
    state = 2007  # the LCG of bench_run_store.cpp's FrameMaker
    for i in range(n):
        vals = []
        for c in range(6):
            state = (state * 6364136223846793005 + 1442695040888963407) & MASK
            vals.append(float(500 + c * 3 + ((state >> 33) % 9)))
        yield i * 100000, i, 0, vals


def size_of(path, create, rows):
    db = sqlite3.connect(path)
    db.execute(create)
    db.executemany("INSERT INTO samples VALUES (" + ",".join("?" * len(rows[0])) + ")", rows)
    db.commit()
    db.execute("VACUUM")
    db.close()
    return os.path.getsize(path)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
    fr = list(frames(n))
    with tempfile.TemporaryDirectory() as tmp:
        blob = size_of(os.path.join(tmp, "blob.db"),
                       "CREATE TABLE samples (t_ns INTEGER PRIMARY KEY, seq INTEGER, saturated INTEGER, v BLOB)",
                       [(t, s, z, struct.pack("<6d", *v)) for t, s, z, v in fr])
        cols = size_of(os.path.join(tmp, "cols.db"),
                       "CREATE TABLE samples (t_ns INTEGER PRIMARY KEY, seq INTEGER, saturated INTEGER, "
                       + ", ".join(f"c{c} REAL" for c in range(6)) + ")",
                       [(t, s, z, *v) for t, s, z, v in fr])
    print(f"{n} frames: BLOB per frame {blob / n:.1f} bytes/sample, REAL column per channel {cols / n:.1f} bytes/sample")


if __name__ == "__main__":
    main()
