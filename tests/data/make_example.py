#!/usr/bin/env python3
"""Writes example-session.csv: the raw readings of one simulated clause 7 campaign.

The data set ships with the project (scripts/demo analyses it; tests check that the analysis
recovers the truth below). It is generated, not measured, from this stated truth:

  site latitude 40 deg N; Earth rate seen by an upright axis 15.041 sin 40 = 9.668 deg/h
  K_true = 2768.1234 counts/deg in inertial space, with a +3 ppm bow over a full turn
  table positioning error uniform within +-0.08 arcsec (inside the 0.10 arcsec MPE)
  gyro angle error: tilt psi = 0.1 deg (-0.0785 sin 2theta arcsec), scale error +0.4 ppm,
      white noise 0.06 arcsec; rate error +0.3 ppm per 100 deg/s away from 60 deg/s;
      Earth-rate compensation residual 0.04 deg/h when pointing north, 0.02 deg/h east
  zero drift: bias 0.002 deg/h plus a random walk, read every 5 min after 1 h warm-up

Run it again only to change the truth; it is seeded, so it rewrites the same bytes.
"""
import math
import random

random.seed(20261213)

LAT = 40.0
OMEGA_E_DEG_H = 7.292115e-5 * 180 / math.pi * 3600
OMEGA_UP_DEG_S = OMEGA_E_DEG_H * math.sin(math.radians(LAT)) / 3600
K_TRUE = 2768.1234
RATES = [1, 10, 60, 100, 150, 200, 250, 300]
POINTS = [30 * i for i in range(1, 13)]


def run_time(theta, rate):
    # 2 s acceleration allowance + cruise + 2 s settle, as the clause 7.4 procedure does it
    return 2.0 + theta / rate + 2.0


rows = []
# 7.1: six runs 0 -> 60 ... 360 deg at 60 deg/s, each from a fresh zero
for theta in (60, 120, 180, 240, 300, 360):
    t = run_time(theta, 60)
    inertial = theta + OMEGA_UP_DEG_S * t
    bow = 1 + 3e-6 * math.sin(math.pi * theta / 360)
    counts = round(K_TRUE * bow * inertial)
    rows.append(f"K,1,60,up,{theta},{t:.3f},{theta},{counts},")

# 7.3: 15 readings 5 min apart after a 1 h warm-up
walk = 0.0
for u in range(15):
    t = 3600 + 300 * u
    walk += random.gauss(0, 0.00002)
    m = 0.002 / 3600 * (t - 3600) + walk + random.gauss(0, 0.000005)
    rows.append(f"Bs,1,,up,,{t},,,{m:.9f}")


def e_row(repeat, rate, pointing, theta):
    s = theta + random.uniform(-0.08, 0.08) / 3600
    t = run_time(theta, rate)
    err = -0.0785 * math.sin(math.radians(2 * theta))        # A.4.2 tilt, arcsec
    err += 0.4e-6 * theta * 3600                              # scale error
    err += 0.3e-6 * (rate - 60) / 100 * theta * 3600          # rate-dependent integration
    err += {"up": 0.0, "north": 0.04, "east": 0.02}[pointing] * t  # deg/h * s = arcsec
    err += random.gauss(0, 0.06)
    m = s + err / 3600
    return f"E,{repeat},{rate},{pointing},{theta},{t:.3f},{s:.9f},,{m:.9f}"


for repeat in range(1, 11):  # 7.4 / 7.5 at the reference conditions
    for theta in POINTS:
        rows.append(e_row(repeat, 60, "up", theta))
for rate in RATES:  # 7.6
    if rate != 60:
        for theta in POINTS:
            rows.append(e_row(1, rate, "up", theta))
for pointing in ("north", "east"):  # 7.7
    for theta in POINTS:
        rows.append(e_row(1, 60, pointing, theta))

with open("example-session.csv", "w") as f:
    f.write("# gyrocal raw readings: simulated clause 7 campaign (tests/data/make_example.py)\n")
    f.write("item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg\n")
    f.write("\n".join(rows) + "\n")
