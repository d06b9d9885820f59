"""Writes the reference CSV beside each vendored TRC sample, with a reader that is not ours.

    python3 -m venv venv && venv/bin/pip install trc-data-reader==0.4.1
    venv/bin/python make_references.py

Each reference has one row per marker per frame, `frame,time_s,marker,x,y,z`, in mm (the
file's Units converted), `repr` precision; a missing coordinate is written NaN.
"""

import csv
import math
from pathlib import Path

from trc import TRCData  # the trc-data-reader package

MM_PER_UNIT = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}
HERE = Path(__file__).parent


def write_reference(trc_path: Path) -> None:
    data = TRCData()
    data.load(str(trc_path))
    scale = MM_PER_UNIT[data["Units"]]
    out_path = trc_path.with_suffix(".reference.csv")
    with open(out_path, "w", newline="") as out:
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(["frame", "time_s", "marker", "x", "y", "z"])
        for frame, time in zip(data["Frame#"], data["Time"]):
            _, points = data[frame]
            for marker, point in zip(data["Markers"], points):
                writer.writerow(
                    [frame, repr(time), marker]
                    + ["NaN" if math.isnan(v) else repr(v * scale) for v in point]
                )
    print(f"{out_path.name}: {len(data['Frame#'])} frames of {len(data['Markers'])} markers")


for path in sorted(HERE.glob("*.trc")):
    write_reference(path)
