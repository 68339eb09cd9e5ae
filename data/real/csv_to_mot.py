#!/usr/bin/env python3
"""Writes data/real/walk_grf.mot: the three bundled stances (walk_fp4_right_stance.csv,
walk_fp2_left_stance.csv, walk_fp1_right_partial.csv) as one OpenSim ground-reaction storage
file on the Nexus trial clock, as OpenSim's ExternalLoads read it.

Per plate and sample (CSV: ground on the foot, x = walker's right, y = walking direction, z up,
moments about the plate's surface centre; see README.md):
  centre of pressure (lab, m)  x = cx - my/fz,  y = cy + mx/fz      (fz == 0: 0, 0)
  free torque about the vertical through it  Tz = mz - xr*fy + yr*fx (xr, yr from the plate centre)
OpenSim ground axes: X = lab y (forward), Y = lab z (up), Z = lab x (right), so
  ground_force_S_v = (fy, fz, fx), ground_force_S_p = (y, 0, x), ground_torque_S_ = (0, Tz, 0).
No filtering or resampling. Run from the repository root: python3 data/real/csv_to_mot.py
"""
import csv

DT = 0.0005
# file, side, Nexus time of the first row (s), plate centre in the lab (m)
PLATES = [
    ("walk_fp4_right_stance.csv", "r", 1.6110, (0.0, -0.259)),
    ("walk_fp2_left_stance.csv", "l", 2.1740, (-0.236, 0.254)),
    ("walk_fp1_right_partial.csv", "r", 2.6970, (0.0, 0.765)),
]


def rows(path):
    with open(path) as f:
        r = csv.reader(f)
        next(r)
        return [[float(x) for x in row] for row in r]


def fmt(x, d):
    s = f"{x:.{d}f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def main():
    side = {"r": {}, "l": {}}
    for name, s, t0, (cx, cy) in PLATES:
        k0 = round(t0 / DT)
        for i, (t, fx, fy, fz, mx, my, mz) in enumerate(rows(f"data/real/{name}")):
            if fz != 0.0:
                xr, yr = -my / fz, mx / fz
                tz = mz - xr * fy + yr * fx
                p = (cy + yr, 0.0, cx + xr)
            else:
                tz, p = 0.0, (0.0, 0.0, 0.0)
            side[s][k0 + i] = ((fy, fz, fx), p, (0.0, tz, 0.0))
    ks = sorted(set(side["r"]) | set(side["l"]))
    k_first, k_last = ks[0], ks[-1]
    zero = ((0.0,) * 3, (0.0,) * 3, (0.0,) * 3)
    cols = ["time"]
    for s in "rl":
        cols += [f"ground_force_{s}_v{a}" for a in "xyz"] + [f"ground_force_{s}_p{a}" for a in "xyz"]
    for s in "rl":
        cols += [f"ground_torque_{s}_{a}" for a in "xyz"]
    n = k_last - k_first + 1
    out = [
        "walk_grf.mot",
        "version=1",
        f"nRows={n}",
        f"nColumns={len(cols)}",
        "inDegrees=yes",
        "source=Kinetics Toolkit sample trial data/walk.c3d (GitHub kineticstoolkit/kineticstoolkit, "
        "Felix Chenier, Apache-2.0); plates FP4, FP2, FP1 converted by soleguard, see data/real/README.md",
        "endheader",
        "\t".join(cols),
    ]
    for k in range(k_first, k_last + 1):
        cells = [fmt(k * DT, 4)]
        for s in "rl":
            f, p, _ = side[s].get(k, zero)
            cells += [fmt(x, 4) for x in f] + [fmt(x, 7) for x in p]
        for s in "rl":
            cells += [fmt(x, 5) for x in side[s].get(k, zero)[2]]
        out.append("\t".join(cells))
    with open("data/real/walk_grf.mot", "w") as f:
        f.write("\n".join(out) + "\n")


main()
