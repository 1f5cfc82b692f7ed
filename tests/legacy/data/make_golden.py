#!/usr/bin/env python3
"""Golden data for tests/legacy/test_golden.cpp, written once and committed.

    python3 tests/legacy/data/make_golden.py tests/legacy/data

Writes golden/ (a legacy folder: timing.txt, accelx.txt, accely.txt, gyro.txt, cal.txt) and
golden/expected/ and golden/expected-threshold/ (the eight intermediate files plus final.txt) computed by
this independent, plain-Python reading of the report's pipeline (docs/pipeline.md), not by memsnav.
"""
import math
import os
import random
import sys

G0 = 9.80665


def make_folder(d):
    rnd = random.Random(2007)
    n = 60
    t = 0.0
    times, ax, ay, g = [], [], [], []
    for i in range(n):
        times.append(round(t, 3))
        t += 0.165 + rnd.choice([0.0, 0.0, 0.0, 0.01, 0.095])  # report 6.6: 0.165 s, up to 0.26 s
        # stationary, then a clockwise turn, then forward/right pushes with noise of a few counts
        if i < 10:
            a, b, r = 0, 0, 0
        elif i < 20:
            a, b, r = 0, 0, 25
        elif i < 30:
            a, b, r = 30, 8, 0
        elif i < 40:
            a, b, r = -30, -8, -10
        else:
            a, b, r = 0, 12 if i < 45 else -12, 0
        ax.append(511 + a + rnd.randint(-3, 3))
        ay.append(508 + b + rnd.randint(-3, 3))
        g.append(514 + r + rnd.randint(-2, 2))
    os.makedirs(d, exist_ok=True)
    for name, vals in (("timing.txt", times), ("accelx.txt", ax), ("accely.txt", ay), ("gyro.txt", g)):
        with open(os.path.join(d, name), "w") as f:
            f.write("".join(f"{v}\n" for v in vals))
    with open(os.path.join(d, "cal.txt"), "w") as f:
        f.write("2.4975\n2.4829\n2.5122\n")


def pipeline(d, out, threshold=0.0, sf_acc=1.0, sf_gyro=0.0125, vref=5.0, bits=10):
    rd = lambda name: [float(x) for x in open(os.path.join(d, name)).read().split()]
    t, cx, cy, cg = rd("timing.txt"), rd("accelx.txt"), rd("accely.txt"), rd("gyro.txt")
    bx, by, bg = rd("cal.txt")
    k = vref / (2 ** bits - 1)
    vx_cal = [c * k - bx for c in cx]
    vy_cal = [c * k - by for c in cy]
    vg_cal = [c * k - bg for c in cg]
    def acc(v, sf):
        a = v / sf * G0
        return 0.0 if abs(a) < threshold else a
    vx = vy = G = X = Y = 0.0
    px, py, pg, xs, ys = [], [], [], [], []
    for i in range(len(t) - 1):
        dt = t[i + 1] - t[i]
        a_x, a_y, rate = acc(vx_cal[i], sf_acc), acc(vy_cal[i], sf_acc), vg_cal[i] / sf_gyro
        dx = vx * dt + 0.5 * a_x * dt * dt
        dy = vy * dt + 0.5 * a_y * dt * dt
        vx += a_x * dt
        vy += a_y * dt
        G += rate * dt
        phi = math.atan2(dy, dx) + math.radians(G)
        P = math.hypot(dx, dy)
        X += P * math.cos(phi)
        Y += P * math.sin(phi)
        px.append(dx); py.append(dy); pg.append(G); xs.append(X); ys.append(Y)
    os.makedirs(out, exist_ok=True)
    for name, vals in (("accelxcal.txt", vx_cal), ("accelycal.txt", vy_cal), ("gyrocal.txt", vg_cal),
                       ("positionx.txt", px), ("positiony.txt", py), ("positiong.txt", pg),
                       ("xposition.txt", xs), ("yposition.txt", ys)):
        with open(os.path.join(out, name), "w") as f:
            f.write("".join(f"{v!r}\n" for v in vals))
    with open(os.path.join(out, "final.txt"), "w") as f:
        f.write(f"{X!r}\n{Y!r}\n{G!r}\n{len(t)}\n")
    return X, Y, G, len(t)


if __name__ == "__main__":
    base = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    folder = os.path.join(base, "golden")
    make_folder(folder)
    print("expected", pipeline(folder, os.path.join(folder, "expected")))
    print("expected-threshold", pipeline(folder, os.path.join(folder, "expected-threshold"), threshold=0.15))
