#!/usr/bin/env python3
"""Write calibration-poses.csv: 300 poses of a wrist built 3-4 mm off the default layout,
with encoder offsets of about 1 mm, measured with 1e-4 rad angle noise and 1e-5 m
reading noise (seeded). `nswrist calibrate --data tests/data/calibration-poses.csv`
should recover the layout below to about 1e-4 m. Also writes calibration-8-poses.csv
and calibration-one-pose.csv, two data sets that do not identify every parameter.

True layout (m): the default of the design notes plus
  dA1 = (+0.003, -0.002, +0.004), dA2 = (-0.004, +0.001, -0.003),
  dB1 = (+0.002, +0.003, -0.001), dB2 = (-0.001, -0.004, +0.002),
  offsets (o1, o2) = (+0.0012, -0.0008): reading = true length - offset.
"""
import math
import random

rng = random.Random(2026)
phi = math.pi / 4
A = [[0.20 * math.cos(phi), 0.20 * math.sin(phi), -0.30],
     [0.20 * math.cos(-phi), 0.20 * math.sin(-phi), -0.30]]
B = [[0.15 * math.cos(phi), 0.15 * math.sin(phi), 0.05],
     [0.15 * math.cos(-phi), 0.15 * math.sin(-phi), 0.05]]
dA = [[0.003, -0.002, 0.004], [-0.004, 0.001, -0.003]]
dB = [[0.002, 0.003, -0.001], [-0.001, -0.004, 0.002]]
offsets = [0.0012, -0.0008]
A = [[a + d for a, d in zip(p, q)] for p, q in zip(A, dA)]
B = [[b + d for b, d in zip(p, q)] for p, q in zip(B, dB)]


def rotation(al, be, ga):
    """R = Rz(gamma) Ry(beta) Rx(alpha) (eq. 1)."""
    ca, sa, cb, sb, cg, sg = (math.cos(al), math.sin(al), math.cos(be), math.sin(be),
                              math.cos(ga), math.sin(ga))
    return [[cb * cg, sa * sb * cg - ca * sg, ca * sb * cg + sa * sg],
            [cb * sg, sa * sb * sg + ca * cg, ca * sb * sg - sa * cg],
            [-sb, sa * cb, ca * cb]]


rows = ["alpha,beta,gamma,d1,d2"]
for _ in range(300):
    q = [rng.uniform(-1, 1) for _ in range(3)]
    r = rotation(*q)
    readings = []
    for i in range(2):
        p = [sum(r[j][k] * B[i][k] for k in range(3)) for j in range(3)]
        d = math.sqrt(sum((p[j] - A[i][j]) ** 2 for j in range(3)))
        readings.append(d - offsets[i] + rng.gauss(0, 1e-5))
    measured = [x + rng.gauss(0, 1e-4) for x in q]
    rows.append(",".join(f"{x:.9f}" for x in measured + readings))



def write(name, lines):
    with open(__file__.replace("make-calibration-poses.py", name), "w") as f:
        f.write("\n".join(lines) + "\n")


write("calibration-poses.csv", rows)
# Data that cannot identify the 14 parameters; `nswrist calibrate` must refuse them
# (exit 1, no geometry written) unless --force:
# the first 8 poses only (2 residual degrees of freedom: the offsets' std is ~1e-3 m),
write("calibration-8-poses.csv", rows[:9])
# and 300 readings of one and the same pose (the Jacobian has rank 2).
write("calibration-one-pose.csv", rows[:1] + [rows[1]] * 300)
