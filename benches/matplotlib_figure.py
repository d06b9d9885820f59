"""The figure a user would otherwise make: the same axes, markers and cube as `axiscal render`,
as a matplotlib 3D plot saved to PNG. Used only to compare speed (BENCHMARKS.md).

    python3 benches/matplotlib_figure.py REPORT.json MEASUREMENTS.csv OUT.png
"""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(report_path, measurements_path, out_path):
    report = json.load(open(report_path))
    rows = list(csv.DictReader(line for line in open(measurements_path) if not line.startswith("#")))
    fig = plt.figure(figsize=(19.2, 10.8), dpi=100)
    ax = fig.add_subplot(projection="3d")
    # The calibration cube's edges, in the measurement frame (mm).
    side = 533.4
    for a in range(3):
        for i in (0, side):
            for j in (0, side):
                p = np.zeros((2, 3))
                others = [k for k in range(3) if k != a]
                p[:, others[0]] = i
                p[:, others[1]] = j
                p[1, a] = side
                ax.plot(p[:, 0], p[:, 1], p[:, 2], color="0.6", linewidth=3)
    # Markers coloured by pose.
    poses = {}
    for r in rows:
        if r["x"]:
            poses.setdefault((r["joint"], r["pose"], r["marker"]), []).append(
                (float(r["x"]), float(r["y"]), float(r["z"]))
            )
    points = np.array([np.mean(v, axis=0) for v in poses.values()])
    colours = [int(k[1]) for k in poses]
    ax.scatter(points[:, 0], points[:, 1], points[:, 2], c=colours, cmap="viridis", s=12)
    # Calibrated axes, 700 mm long around their points.
    for axis in report["axes"]:
        p, d = np.array(axis["point"]), np.array(axis["direction"])
        centre = p + d * np.dot(points.mean(axis=0) - p, d)
        seg = np.array([centre - 350 * d, centre + 350 * d])
        ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color="tab:orange", linewidth=3)
        ax.text(*seg[1], "J%d" % axis["joint"])
    ax.set_xlabel("x mm")
    ax.set_ylabel("y mm")
    ax.set_zlabel("z mm")
    ax.set_title("calibrated axes, markers and the calibration cube")
    fig.savefig(out_path)


if __name__ == "__main__":
    main(*sys.argv[1:4])
