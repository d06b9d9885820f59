#!/usr/bin/env python3
"""Reference data for the C3D reader's tests, made by independent readers.

Made with ezc3d 1.7.2 (PyPI `ezc3d`, the pyomeca C++ reader with Python bindings) for every
file it reads; ezc3d 1.7.2 refuses SGI/MIPS files ("MIPS processor type not supported yet"),
so sgi_int.c3d is read with the `c3d` package 0.6.0 (PyPI `c3d`, pure Python) instead. numpy
came with them (2.4.6). Each output names the reader that made it.

The samples are the project's shared data beside the repository (`../shared/data/c3d/`),
never copied into it; the references are written there too, into its `reference/`. Run from
the repository's root:

    pip install ezc3d==1.7.2 c3d==0.6.0
    python3 tests/data/c3d/make_reference.py

evart.c3d: ezc3d takes the analog samples per frame as int(ANALOG:RATE / POINT:RATE) =
int(1000 / 60) = 16 where the header says 17, and so reads every frame after the first out
of the analog data (the `c3d` package does the same, and then refuses the file). The header,
the file's length and the markers' rigid distances all say 17 (README.md beside this
script), so ezc3d reads a copy of evart.c3d whose ANALOG:RATE is 1020 Hz (17 x 60) instead:
that one number changed, the points are still decoded by ezc3d alone.

For every NAME.c3d of SAMPLES it writes:
- reference/NAME.csv: frame,marker,x,y,z: one row per point of every frame, frame-major, the
  frame as the file numbers it, marker = label, x y z in mm as Python's repr of the value the
  reader returned (exact for ezc3d, which returns doubles; the `c3d` package returns float32
  values, exact to float32); x y z empty where the reader says the point is invalid.
- reference/NAME.json: what the reader found: frames, first frame, rate, points, labels,
  POINT:UNITS (null where the file has none), POINT:SCALE, and the count of invalid points.

Frame numbers: ezc3d reports the header's first frame 0-based (it subtracts 1 from the
1-based number the file stores, unless the file stores 0); every file here stores 1 or more,
so the file's number is ezc3d's plus 1. The `c3d` package reports the file's number.
Units: neither reader converts; this script converts "m" and "cm" to mm (every file here is
in mm or has no POINT:UNITS, which the tests take as mm). ezc3d invents an empty POINT:UNITS
where the file has none; that is written as null.
"""

import csv
import importlib.metadata
import json
import pathlib
import struct
import sys
import tempfile

import numpy as np

DATA = pathlib.Path(__file__).resolve().parents[3].parent / "shared" / "data" / "c3d"
OUT = DATA / "reference"
# The samples the tests compare with their references (README.md beside this script).
SAMPLES = [
    "pc_int.c3d",
    "pc_real.c3d",
    "dec_real.c3d",
    "sgi_int.c3d",
    "evart.c3d",
    "codamotion_gaitwands_19970212.c3d",
    "Capture0002.c3d",
    "basketball.c3d",
]
MM_PER_UNIT = {"": 1.0, "mm": 1.0, "cm": 10.0, "m": 1000.0}

# (group, parameter, value) to change in a copy before ezc3d reads it; see the docstring.
CORRECTIONS = {"evart.c3d": ("ANALOG", "RATE", 1020.0)}


def float_bytes(value, processor):
    """A float as the file's processor stores it: 84 Intel, 85 DEC (VAX F), 86 MIPS."""
    if processor == 86:
        return struct.pack(">f", value)
    if processor == 85:  # VAX F: IEEE of 4x the value, its 16-bit halves swapped
        high, low = struct.unpack(">HH", struct.pack(">f", value * 4))
        return struct.pack("<HH", high, low)
    return struct.pack("<f", value)


def copy_with_scalar_float(path, group, name, value, folder):
    """Writes a copy of the C3D file at `path` into `folder` with one scalar float
    parameter changed, walking the parameter records as the C3D guide lays them out."""
    data = bytearray(path.read_bytes())
    start = (data[0] - 1) * 512
    processor = data[start + 3]
    order = ">" if processor == 86 else "<"
    groups, at = {}, start + 4
    while True:
        length, ident = struct.unpack("bb", data[at : at + 2])
        length = abs(length)
        if length == 0:
            break
        record = data[at + 2 : at + 2 + length].decode("latin-1").upper()
        (to_next,) = struct.unpack(order + "h", data[at + 2 + length : at + 4 + length])
        body = at + 4 + length
        if ident < 0:
            groups[-ident] = record
        elif groups.get(ident) == group and record == name:
            if data[body : body + 2] != b"\x04\x00":
                raise ValueError(f"{path.name}: {group}:{name} is not a scalar float")
            data[body + 2 : body + 6] = float_bytes(value, processor)
            copy = pathlib.Path(folder) / path.name
            copy.write_bytes(data)
            return copy
        if to_next <= 0:
            break
        at += 2 + length + to_next
    raise ValueError(f"{path.name}: no {group}:{name}")


def read_with_ezc3d(path):
    import ezc3d

    c = ezc3d.c3d(str(path))
    point = c["parameters"]["POINT"]
    xyz = c["data"]["points"][:3]  # (3, markers, frames), NaN where invalid
    markers = xyz.shape[1]
    labels = []
    part = 1
    while len(labels) < markers:
        name = "LABELS" if part == 1 else f"LABELS{part}"
        if name not in point:
            break
        labels += [str(label).rstrip() for label in point[name]["value"]]
        part += 1
    units = point.get("UNITS", {}).get("value", [])
    rate = point["RATE"]["value"][0] if "RATE" in point else c["header"]["points"]["frame_rate"]
    return {
        "reader": "ezc3d " + importlib.metadata.version("ezc3d"),
        "first_frame": int(c["header"]["points"]["first_frame"]) + 1,
        "rate_hz": float(rate),
        "labels": labels[:markers],
        "units": str(units[0]).strip() if len(units) else None,
        "point_scale": float(point["SCALE"]["value"][0]),
        "frames": [[xyz[:, m, f] for m in range(markers)] for f in range(xyz.shape[2])],
    }


def read_with_c3d(path):
    import c3d

    with open(path, "rb") as handle:
        reader = c3d.Reader(handle)
        frames = []
        for _, points, _ in reader.read_frames():
            frames.append(
                [np.full(3, np.nan) if p[3] < 0 else p[:3].astype(np.float64) for p in points]
            )
        units = reader.get("POINT:UNITS")
        return {
            "reader": "c3d " + importlib.metadata.version("c3d"),
            "first_frame": int(reader.first_frame),
            "rate_hz": float(reader.point_rate),
            "labels": [label.rstrip() for label in reader.point_labels][: reader.point_used],
            "units": units.string_value.strip() if units is not None else None,
            "point_scale": float(reader.point_scale),
            "frames": frames,
        }


def main():
    OUT.mkdir(exist_ok=True)
    for path in sorted(DATA / name for name in SAMPLES):
        try:
            if path.name in CORRECTIONS:
                group, name, value = CORRECTIONS[path.name]
                with tempfile.TemporaryDirectory() as folder:
                    found = read_with_ezc3d(copy_with_scalar_float(path, group, name, value, folder))
                found["reader"] += f" (from a copy with {group}:{name} = {value:g})"
            else:
                found = read_with_ezc3d(path)
        except RuntimeError as refusal:  # MIPS
            print(f"{path.name}: ezc3d refuses it ({refusal}); reading it with c3d", file=sys.stderr)
            found = read_with_c3d(path)
        mm = MM_PER_UNIT[(found["units"] or "").lower()]
        invalid = 0
        with open(OUT / f"{path.stem}.csv", "w", newline="") as out:
            rows = csv.writer(out, lineterminator="\n")
            rows.writerow(["frame", "marker", "x", "y", "z"])
            for index, frame in enumerate(found["frames"]):
                for label, xyz in zip(found["labels"], frame):
                    if np.isnan(xyz).any():
                        invalid += 1
                        values = ["", "", ""]
                    else:
                        values = [repr(float(v) * mm) for v in xyz]
                    rows.writerow([found["first_frame"] + index, label, *values])
        summary = {
            "file": path.name,
            "reader": found["reader"],
            "frames": len(found["frames"]),
            "first_frame": found["first_frame"],
            "rate_hz": found["rate_hz"],
            "points": len(found["labels"]),
            "labels": found["labels"],
            "units": found["units"],
            "point_scale": found["point_scale"],
            "invalid_points": invalid,
        }
        with open(OUT / f"{path.stem}.json", "w") as out:
            json.dump(summary, out, indent=1)
            out.write("\n")
        print(f"{path.name}: {summary['frames']} frames of {summary['points']} points, "
              f"{invalid} invalid, by {found['reader']}")


if __name__ == "__main__":
    main()
