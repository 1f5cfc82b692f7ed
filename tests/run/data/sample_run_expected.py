#!/usr/bin/env python3
"""Independent computation of `memsnav run`'s final position on the bundled data/sample-run.csv.

    python3 tests/run/data/sample_run_expected.py data/sample-run.csv > tests/run/data/sample-run-expected.txt

Plain Python (standard library only), written from the report's text, not from memsnav's code:
step 1 (5.2.1) averages the first N = 50 frames of the gyro and the next N of the accelerometers into
biases in volts (counts x Vref / (2^bits - 1)); the remaining frames are integrated with the report's
formulas (5.2.2-5.2.5): acceleration = (V - bias) / sensitivity x g, rate = (V - bias) / sensitivity,
dX = v dt + a dt^2 / 2 in the body frame, heading G += rate dt (clockwise positive),
Phi = atan2(dY, dX) + G, P = |(dX, dY)|, X += P cos Phi, Y += P sin Phi.
Sensitivities are the profiles' typical values: ADXL203 1000 mV/g, ADXRS150 12.5 mV/(deg/s).
"""
import math
import sys

G0 = 9.80665
N = 50
VREF, BITS = 5.0, 10
SF_ACC_V_PER_G, SF_GYRO_V_PER_DPS = 1.0, 0.0125


def read(path):
    rows = []
    with open(path) as f:
        header = None
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            if header is None:
                header = line.split(",")
                continue
            rows.append(dict(zip(header, (float(v) for v in line.split(",")))))
    return rows


def final_position(rows):
    k = VREF / (2 ** BITS - 1)
    gyro = [r["gyro_z_counts"] for r in rows[:N]]
    accel = rows[N:2 * N]
    bg = sum(gyro) / N * k
    bx = sum(r["acc_x_counts"] for r in accel) / N * k
    by = sum(r["acc_y_counts"] for r in accel) / N * k
    data = rows[2 * N:]
    vx = vy = G = X = Y = 0.0
    for i in range(len(data) - 1):
        dt = data[i + 1]["t_s"] - data[i]["t_s"]
        ax = (data[i]["acc_x_counts"] * k - bx) / SF_ACC_V_PER_G * G0
        ay = (data[i]["acc_y_counts"] * k - by) / SF_ACC_V_PER_G * G0
        rate = (data[i]["gyro_z_counts"] * k - bg) / SF_GYRO_V_PER_DPS
        dx = vx * dt + 0.5 * ax * dt * dt
        dy = vy * dt + 0.5 * ay * dt * dt
        vx += ax * dt
        vy += ay * dt
        G += rate * dt
        phi = math.atan2(dy, dx) + math.radians(G)
        P = math.hypot(dx, dy)
        X += P * math.cos(phi)
        Y += P * math.sin(phi)
    return X, Y, G, len(data)


if __name__ == "__main__":
    X, Y, G, n = final_position(read(sys.argv[1]))
    print(f"x_m {X!r}\ny_m {Y!r}\nheading_deg {G!r}\nsamples {n}")
