#!/usr/bin/env python3
"""Writes the ROS 2 bags of tests/rosbag.rs with writers that are not axiscal's: `rosbags`
(rosbag2 folders, SQLite3 and MCAP storage, and its CDR serializer, big-endian too) and
Foxglove's `mcap` with `mcap-ros2-support` (single MCAP files with zstd or lz4 chunks). The
values come from a seeded generator and are written to expected.json as well, every float as
the bits of its IEEE 754 double so that the tests compare them exactly.

The calibration takes (calib_*) are a seeded 6-joint arm stepping joints 4, 5 and 6 through
their sweeps, as `ros2 bag record` would hold them, with the same data written as a TRC and a
joint log (calib_*.trc, calib_joints.csv) for axiscal's recording import to compare with;
clock_* are short takes whose stamps jump back or come out of order.

`bench BAG` writes the benchmark's bag instead (mocap4r2 Markers of 20 markers at 240 Hz for
an hour, about 1 GB, zstd MCAP): never committed.

Regenerate (from the repository root, after .ci/setup):
    rm -rf tests/data/rosbag/*/ tests/data/rosbag/*.mcap tests/data/rosbag/calib_*
    target/python-tools/bin/python tests/data/rosbag/make_bags.py
"""

import json
import math
import random
import struct
import sys
from pathlib import Path

from mcap.writer import CompressionType
from mcap_ros2.writer import Writer as McapRos2Writer
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

HERE = Path(__file__).resolve().parent
STORE = get_typestore(Stores.ROS2_HUMBLE)
MOCAP4R2 = {
    "mocap4r2_msgs/msg/Marker": "int8 USE_NAME=0\nint8 USE_INDEX=1\nint8 USE_BOTH=2\n"
    "int8 id_type\nint32 marker_index\nstring marker_name\ngeometry_msgs/Point translation\n",
    "mocap4r2_msgs/msg/Markers": "std_msgs/Header header\nuint32 frame_number\n"
    "mocap4r2_msgs/Marker[] markers\n",
}
for name, text in MOCAP4R2.items():
    STORE.register(get_types_from_msg(text, name))

JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
          "wrist_2_joint", "wrist_3_joint"]
START_NS = 1_700_000_000_000_000_000
PERIOD_NS = 10_000_000  # 100 Hz
rng = random.Random(25)


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def value():
    return rng.uniform(-2.0, 2.0)


def stamp(ns):
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def unit_quaternion():
    q = [rng.gauss(0.0, 1.0) for _ in range(4)]
    norm = sum(c * c for c in q) ** 0.5
    return [c / norm for c in q]


# Each generated message is a plain dict (what mcap_ros2 serializes) from which the rosbags
# message and the expected JSON are both made.
def joint_state(ns):
    return {"header": {"stamp": stamp(ns), "frame_id": ""}, "name": JOINTS,
            "position": [value() for _ in JOINTS], "velocity": [0.0] * len(JOINTS),
            "effort": []}


def point_stamped(ns, frame):
    return {"header": {"stamp": stamp(ns), "frame_id": frame},
            "point": {"x": value(), "y": value(), "z": value()}}


def pose(position=None):
    q = unit_quaternion()
    return {"position": position or {"x": value(), "y": value(), "z": value()},
            "orientation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]}}


def pose_stamped(ns, frame):
    return {"header": {"stamp": stamp(ns), "frame_id": frame}, "pose": pose()}


def transform_stamped(ns, parent, child):
    p = pose()
    return {"header": {"stamp": stamp(ns), "frame_id": parent}, "child_frame_id": child,
            "transform": {"translation": p["position"], "rotation": p["orientation"]}}


def mocap_markers(ns, frame_number):
    return {"header": {"stamp": stamp(ns), "frame_id": "mocap"}, "frame_number": frame_number,
            "markers": [{"id_type": 2, "marker_index": i, "marker_name": f"flange_{i}",
                         "translation": {"x": value(), "y": value(), "z": value()}}
                        for i in range(3)]}


def rviz_marker(ns, ident):
    return {"header": {"stamp": stamp(ns), "frame_id": "mocap"}, "ns": "markers", "id": ident,
            "type": 2, "action": 0, "pose": pose(), "scale": {"x": 0.01, "y": 0.01, "z": 0.01},
            "color": {"r": 1.0, "g": 0.5, "b": 0.0, "a": 1.0},
            "lifetime": {"sec": 0, "nanosec": 0}, "frame_locked": False,
            "points": [{"x": 1.0, "y": 2.0, "z": 3.0}], "colors": [], "texture_resource": "",
            "texture": {"header": {"stamp": stamp(0), "frame_id": ""}, "format": "",
                        "data": []},
            "uv_coordinates": [], "text": "", "mesh_resource": "",
            "mesh_file": {"filename": "", "data": []}, "mesh_use_embedded_materials": False}


def marker_array(ns):
    return {"markers": [rviz_marker(ns, i) for i in range(2)]}


def expected(type_name, m):
    """The decoded values the tests expect, floats as bits."""
    def xyz(p):
        return [bits(p["x"]), bits(p["y"]), bits(p["z"])]

    def xyzw(q):
        return [bits(q["x"]), bits(q["y"]), bits(q["z"]), bits(q["w"])]

    def header(h):
        return {"sec": h["stamp"]["sec"], "nanosec": h["stamp"]["nanosec"],
                "frame_id": h["frame_id"]}

    def transform(t):
        return {"header": header(t["header"]), "child_frame_id": t["child_frame_id"],
                "translation": xyz(t["transform"]["translation"]),
                "rotation": xyzw(t["transform"]["rotation"])}

    short = type_name.split("/")[-1]
    if short == "JointState":
        return {"header": header(m["header"]), "name": m["name"],
                "position": [bits(x) for x in m["position"]],
                "velocity": [bits(x) for x in m["velocity"]],
                "effort": [bits(x) for x in m["effort"]]}
    if short == "PointStamped":
        return {"header": header(m["header"]), "point": xyz(m["point"])}
    if short == "PoseStamped":
        return {"header": header(m["header"]), "position": xyz(m["pose"]["position"]),
                "orientation": xyzw(m["pose"]["orientation"])}
    if short == "TransformStamped":
        return transform(m)
    if short == "TFMessage":
        return {"transforms": [transform(t) for t in m["transforms"]]}
    if short == "Markers":
        return {"header": header(m["header"]), "frame_number": m["frame_number"],
                "markers": [{"id_type": k["id_type"], "marker_index": k["marker_index"],
                             "marker_name": k["marker_name"], "translation": xyz(k["translation"])}
                            for k in m["markers"]]}
    if short == "MarkerArray":
        return {"markers": [{"header": header(k["header"]), "ns": k["ns"], "id": k["id"],
                             "position": xyz(k["pose"]["position"]),
                             "orientation": xyzw(k["pose"]["orientation"])}
                            for k in m["markers"]]}
    return None


def to_rosbags(type_name, m):
    """The dict as a rosbags message object of the type (field kinds: 2 a message, 4 a
    sequence)."""
    cls = STORE.types[type_name]
    fields = {}
    msgdef = STORE.get_msgdef(type_name)
    for field_name, desc in msgdef.fields:
        raw = m[field_name]
        if desc[0] == 2:
            fields[field_name] = to_rosbags(desc[1], raw)
        elif desc[0] == 4:
            inner = desc[1][0]
            base = inner[1][0] if isinstance(inner[1], tuple) else inner[1]
            if inner[0] == 2:
                fields[field_name] = [to_rosbags(inner[1], x) for x in raw]
            elif base == "string":
                fields[field_name] = list(raw)
            else:
                import numpy
                dtype = {"float64": numpy.float64, "uint8": numpy.uint8,
                         "float32": numpy.float32}[base]
                fields[field_name] = numpy.array(raw, dtype=dtype)
        else:
            fields[field_name] = raw
    return cls(**fields)


def ros2_msgdef(type_name):
    """The ROS 2 definition text as `ros2 bag record` stores it (builtin_interfaces/Time)."""
    text, _ = STORE.generate_msgdef(type_name, ros_version=2)
    text = text.replace("\ntime stamp", "\nbuiltin_interfaces/Time stamp")
    text = text.replace("duration lifetime", "builtin_interfaces/Duration lifetime")
    if text.startswith("time stamp"):
        text = "builtin_interfaces/Time" + text[4:]
    sep = "=" * 80
    extra = ""
    if "builtin_interfaces/Time" in text:
        extra += f"\n{sep}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
    if "builtin_interfaces/Duration" in text:
        extra += f"\n{sep}\nMSG: builtin_interfaces/Duration\nint32 sec\nuint32 nanosec\n"
    return text.rstrip("\n") + extra


def schedule(topics, count):
    """(log time, topic, type, message) in log-time order, each topic at 100 Hz, interleaved."""
    rows = []
    for i in range(count):
        for k, (topic, type_name, make) in enumerate(topics):
            ns = START_NS + i * PERIOD_NS + k * 1_000_000
            rows.append((ns, topic, type_name, make(ns)))
    return rows


def record(bags, name, storage, path, rows, extra=None):
    summary = {}
    for ns, topic, type_name, _ in rows:
        entry = summary.setdefault(topic, {"type": type_name, "count": 0})
        entry["count"] += 1
    bags[name] = {
        "path": path, "storage": storage, "start_ns": rows[0][0], "end_ns": rows[-1][0],
        "topics": summary,
        "messages": [{"topic": topic, "log_time_ns": ns, "value": expected(type_name, m)}
                     for ns, topic, type_name, m in rows],
        **(extra or {}),
    }


def write_rosbags(path, plugin, rows, big_endian_topics=(), empty_topics=()):
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        connections = {}
        for topic, type_name in empty_topics:
            writer.add_connection(topic, type_name, typestore=STORE)
        for ns, topic, type_name, m in rows:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, type_name, typestore=STORE)
            data = STORE.serialize_cdr(to_rosbags(type_name, m), type_name,
                                       little_endian=topic not in big_endian_topics)
            writer.write(connections[topic], ns, data)


def write_mcap(path, compression, rows, schemas=None):
    with open(path, "wb") as f:
        writer = McapRos2Writer(f, chunk_size=2048, compression=compression)
        registered = {}
        for ns, topic, type_name, m in rows:
            if type_name not in registered:
                text = (schemas or {}).get(type_name) or ros2_msgdef(type_name)
                registered[type_name] = writer.register_msgdef(type_name, text)
            writer.write_message(topic, registered[type_name], m, log_time=ns, publish_time=ns)
        writer.finish()


# The calibration take: a UR-like arm (metres), product of exponentials from q = 0, its axes
# (direction, point) at q = 0; joints 4, 5, 6 stepped from home, 4 steps of 10 degrees each.
ARM = [((0, 0, 1), (0, 0, 0)), ((0, 1, 0), (0, 0, 0.089)), ((0, 1, 0), (0.425, 0, 0.089)),
       ((0, 1, 0), (0.817, 0, 0.089)), ((0, 0, -1), (0.817, 0.109, 0)),
       ((0, 1, 0), (0.817, 0.109, -0.095))]
HOME_RAD = [0.1, -0.5, 0.7, 0.2, 0.3, -0.1]
SWEPT = [3, 4, 5]  # joints 4, 5, 6, 0-based
STEPS, STEP_RAD = 4, math.radians(10.0)
CALIB_PERIOD_NS = 40_000_000  # 25 Hz
STILL_FRAMES, SPEED_RAD_S = 20, math.radians(40.0)
FLANGE_MARKERS = [(0.85, 0.2, -0.07), (0.78, 0.22, -0.12), (0.83, 0.16, -0.14)]
BODY_HOME = (0.817, 0.2, -0.095)
SIGMA_M = 2e-5  # 0.02 mm
BODY_POINT_M = 0.1  # the virtual points axiscal puts on a tracked body, along its axes


def rotate(axis, angle, v):
    """Rodrigues: v turned by angle about the unit axis."""
    c, s = math.cos(angle), math.sin(angle)
    k = axis
    dot = sum(a * b for a, b in zip(k, v))
    cross = (k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0])
    return tuple(v[i] * c + cross[i] * s + k[i] * dot * (1 - c) for i in range(3))


def move(q, x):
    """A point at q = 0 moved to configuration q."""
    for j in reversed(range(len(ARM))):
        axis, point = ARM[j]
        d = tuple(x[i] - point[i] for i in range(3))
        r = rotate(axis, q[j], d)
        x = tuple(r[i] + point[i] for i in range(3))
    return x


def calib_schedule():
    """(angles, velocities) of every frame: still at home, each swept joint stepped and back."""
    frames = [(list(HOME_RAD), [0.0] * 6)] * STILL_FRAMES

    def hold_and_move(index, start, end):
        moving = math.ceil(abs(end - start) / SPEED_RAD_S * 1e9 / CALIB_PERIOD_NS)
        duration = moving * CALIB_PERIOD_NS / 1e9
        for f in range(1, moving + 1):
            u = math.pi * f / moving
            q, v = list(HOME_RAD), [0.0] * 6
            q[index] = start + (end - start) * (0.5 - 0.5 * math.cos(u))
            v[index] = (end - start) * 0.5 * math.sin(u) * math.pi / duration
            frames.append((q, v))
        q = list(HOME_RAD)
        q[index] = end
        frames.extend([(q, [0.0] * 6)] * STILL_FRAMES)

    for index in SWEPT:
        for step in range(1, STEPS + 1):
            start = HOME_RAD[index] + (step - 1) * STEP_RAD
            hold_and_move(index, start, start + STEP_RAD)
        hold_and_move(index, HOME_RAD[index] + STEPS * STEP_RAD, HOME_RAD[index])
    return frames


def noisy(x):
    return tuple(c + rng.gauss(0.0, SIGMA_M) for c in x)


def quaternion_of(q):
    """The flange's orientation at q (from its home orientation, identity) as x, y, z, w."""
    w, x, y, z = 1.0, 0.0, 0.0, 0.0
    for j in range(len(ARM)):  # q_total = q1 q2 ... q6
        axis = ARM[j][0]
        h = q[j] / 2
        bw, bx, by, bz = math.cos(h), *(a * math.sin(h) for a in axis)
        w, x, y, z = (w * bw - x * bx - y * by - z * bz, w * bx + x * bw + y * bz - z * by,
                      w * by - x * bz + y * bw + z * bx, w * bz + x * by - y * bx + z * bw)
    return [x, y, z, w]


def quaternion_turned(xyzw, v):
    x, y, z, w = xyzw
    # v + 2 u x (u x v + w v), u = (x, y, z)
    u = (x, y, z)

    def cross(a, b):
        return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    t = cross(u, v)
    t = tuple(t[i] + w * v[i] for i in range(3))
    t = cross(u, t)
    return tuple(v[i] + 2 * t[i] for i in range(3))


def write_trc(path, labels, frames_mm):
    """A TRC as axiscal writes one (PathFileType 4, mm), time 0 at the first frame."""
    rate = 1e9 / CALIB_PERIOD_NS
    lines = [f"PathFileType\t4\t(X/Y/Z)\t{path.name}",
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
             "OrigDataStartFrame\tOrigNumFrames",
             f"{rate:g}\t{rate:g}\t{len(frames_mm)}\t{len(labels)}\tmm\t{rate:g}\t1\t"
             f"{len(frames_mm)}",
             "Frame#\tTime" + "".join(f"\t{label}\t\t" for label in labels),
             "\t" + "".join(f"\tX{i}\tY{i}\tZ{i}" for i in range(1, len(labels) + 1)), ""]
    for index, points in enumerate(frames_mm):
        cells = [str(index + 1), repr(index * CALIB_PERIOD_NS / 1e9)]
        for p in points:
            cells += [repr(c) for c in p]
        lines.append("\t".join(cells))
    path.write_text("\n".join(lines) + "\n")


def calib_take():
    """The take's messages and its TRCs and joint log: markers as PointStamped on three
    topics, the flange as a body (PoseStamped and /tf), and the joint states."""
    frames = calib_schedule()
    names = ["m1", "m2", "m3"]
    points_rows, pose_rows, tf_rows = [], [], []
    marker_frames, body_frames, log = [], [], ["time_s," + ",".join(
        f"q{j}_rad" for j in range(1, 7))]
    # Joint states 3 ms after each frame, and one before the first: the log covers the take.
    for index, (q, v) in [(-1, frames[0])] + list(enumerate(frames)):
        ns = START_NS + index * CALIB_PERIOD_NS
        joint_ns = ns + 3_000_000
        if index < 0:
            state = {"header": {"stamp": stamp(joint_ns), "frame_id": ""}, "name": JOINTS,
                     "position": q, "velocity": v, "effort": []}
            log.append(",".join([repr((joint_ns - START_NS) / 1e9)] + [repr(a) for a in q]))
            for rows in (points_rows, pose_rows, tf_rows):
                rows.append((joint_ns, "/joint_states", "sensor_msgs/msg/JointState", state))
            continue
        state = {"header": {"stamp": stamp(joint_ns), "frame_id": ""}, "name": JOINTS,
                 "position": q, "velocity": v, "effort": []}
        log.append(",".join([repr((joint_ns - START_NS) / 1e9)] + [repr(a) for a in q]))
        markers = [noisy(move(q, m)) for m in FLANGE_MARKERS]
        marker_frames.append([tuple(c * 1000.0 for c in p) for p in markers])
        points_rows.append((joint_ns, "/joint_states", "sensor_msgs/msg/JointState", state))
        for k, (name, p) in enumerate(zip(names, markers)):
            points_rows.append((ns + (k + 1) * 1000, f"/mocap/{name}",
                                "geometry_msgs/msg/PointStamped",
                                {"header": {"stamp": stamp(ns), "frame_id": "mocap"},
                                 "point": {"x": p[0], "y": p[1], "z": p[2]}}))
        origin = noisy(move(q, BODY_HOME))
        turn = [rng.gauss(0.0, 1e-5) for _ in range(3)]
        xyzw = quaternion_of([a + turn[k % 3] * (k in SWEPT) for k, a in enumerate(q)])
        body_mm = [tuple(c * 1000.0 for c in origin)]
        for axis in [(BODY_POINT_M, 0, 0), (0, BODY_POINT_M, 0), (0, 0, BODY_POINT_M)]:
            p = quaternion_turned(xyzw, axis)
            body_mm.append(tuple((origin[i] + p[i]) * 1000.0 for i in range(3)))
        body_frames.append(body_mm)
        body = {"position": {"x": origin[0], "y": origin[1], "z": origin[2]},
                "orientation": dict(zip("xyzw", xyzw))}
        pose_rows.append((joint_ns, "/joint_states", "sensor_msgs/msg/JointState", state))
        pose_rows.append((ns + 1000, "/vrpn_mocap/flange/pose", "geometry_msgs/msg/PoseStamped",
                          {"header": {"stamp": stamp(ns), "frame_id": "world"}, "pose": body}))
        tf_rows.append((joint_ns, "/joint_states", "sensor_msgs/msg/JointState", state))
        transforms = [{"header": {"stamp": stamp(ns), "frame_id": "world"},
                       "child_frame_id": child,
                       "transform": {"translation": t["position"], "rotation": t["orientation"]}}
                      for child, t in [("base_link", {"position": {"x": 0.0, "y": 0.0, "z": 0.0},
                                                      "orientation": dict(zip("xyzw", [0.0, 0.0, 0.0, 1.0]))}),
                                       ("flange_mocap", body)]]
        tf_rows.append((ns + 1000, "/tf", "tf2_msgs/msg/TFMessage", {"transforms": transforms}))
    by_time = lambda rows: sorted(rows, key=lambda r: r[0])
    write_trc(HERE / "calib_points.trc", names, marker_frames)
    write_trc(HERE / "calib_body.trc", ["body_origin", "body_x", "body_y", "body_z"], body_frames)
    (HERE / "calib_joints.csv").write_text("\n".join(log) + "\n")
    return by_time(points_rows), by_time(pose_rows), by_time(tf_rows)


def clock_takes(points_rows):
    """Short takes from the first 40 frames: one whose marker stamps jump back by 5 s half-way,
    one with three marker messages stamped 15 ms early (out of order)."""
    first = [r for r in points_rows if r[0] < START_NS + 40 * CALIB_PERIOD_NS]

    def restamped(rows, change):
        """The m1 messages' stamps changed, by their number from 0."""
        out, number = [], 0
        for ns, topic, type_name, m in rows:
            if topic == "/mocap/m1":
                stamped = change(number, m["header"]["stamp"]["sec"] * 1_000_000_000
                                 + m["header"]["stamp"]["nanosec"])
                m = dict(m, header={"stamp": stamp(stamped), "frame_id": "mocap"})
                number += 1
            out.append((ns, topic, type_name, m))
        return out
    jump = restamped(first, lambda n, ns: ns - 5_000_000_000 if n > 20 else ns)
    out_of_order = restamped(first, lambda n, ns: ns - 55_000_000 if n in (10, 20, 30) else ns)
    return jump, out_of_order


def bench(path):
    """An hour of mocap4r2 Markers, 20 markers at 240 Hz, with joint states at 240 Hz, in an
    uncompressed MCAP (about 1 GB): the import benchmark's bag. Each message is serialized
    once by rosbags and then only its stamp, frame number and coordinates are changed in
    place, so that an hour is written in a minute."""
    from mcap.writer import Writer as McapWriter
    period = 1_000_000_000 // 240
    cloud = [(0.8 + 0.01 * i, 0.2 - 0.005 * i, -0.1 + 0.003 * i) for i in range(20)]
    joints = joint_state(0)
    joints["position"] = HOME_RAD
    markers = {"header": {"stamp": stamp(0), "frame_id": "mocap"}, "frame_number": 0x7A5B3C1D,
               "markers": [{"id_type": 0, "marker_index": i, "marker_name": f"m{i:02}",
                            "translation": {"x": x, "y": y, "z": z}}
                           for i, (x, y, z) in enumerate(cloud)]}
    templates = {}
    for topic, type_name, m in [("/joint_states", "sensor_msgs/msg/JointState", joints),
                                ("/markers", "mocap4r2_msgs/msg/Markers", markers)]:
        templates[topic] = bytearray(STORE.serialize_cdr(to_rosbags(type_name, m), type_name))
    # Where the frame number and each marker's x lie: found by their values, which are unique.
    frame_at = bytes(templates["/markers"]).index(struct.pack("<I", 0x7A5B3C1D))
    xs = [bytes(templates["/markers"]).index(struct.pack("<d", x)) for x, _, _ in cloud]
    with open(path, "wb") as f:
        writer = McapWriter(f, chunk_size=4 << 20, compression=CompressionType.NONE)
        writer.start(profile="ros2", library="make_bags.py")
        channels = {}
        for topic, type_name in [("/joint_states", "sensor_msgs/msg/JointState"),
                                 ("/markers", "mocap4r2_msgs/msg/Markers")]:
            schema = writer.register_schema(type_name, "ros2msg",
                                            ros2_msgdef(type_name).encode())
            channels[topic] = writer.register_channel(topic, "cdr", schema)
        for frame in range(240 * 3600):
            ns = START_NS + frame * period
            for topic, data in templates.items():
                struct.pack_into("<iI", data, 4, ns // 1_000_000_000, ns % 1_000_000_000)
            data = templates["/markers"]
            struct.pack_into("<I", data, frame_at, frame)
            wobble = 1e-5 * (frame % 7)
            for at, (x, _, _) in zip(xs, cloud):
                struct.pack_into("<d", data, at, x + wobble)
            writer.add_message(channels["/joint_states"], log_time=ns, publish_time=ns,
                               data=bytes(templates["/joint_states"]), sequence=frame)
            writer.add_message(channels["/markers"], log_time=ns + 1000,
                               publish_time=ns + 1000, data=bytes(data), sequence=frame)
        writer.finish()


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "bench":
        bench(sys.argv[2])
        return
    bags = {}
    joints_points = schedule([
        ("/joint_states", "sensor_msgs/msg/JointState", joint_state),
        ("/mocap/m1", "geometry_msgs/msg/PointStamped", lambda ns: point_stamped(ns, "mocap")),
        ("/mocap/m2", "geometry_msgs/msg/PointStamped", lambda ns: point_stamped(ns, "mocap")),
    ], 12)
    write_rosbags(HERE / "joints_points_db3", StoragePlugin.SQLITE3, joints_points)
    record(bags, "joints_points_db3", "sqlite3", "joints_points_db3", joints_points)
    write_rosbags(HERE / "joints_points_mcap", StoragePlugin.MCAP, joints_points)
    record(bags, "joints_points_mcap", "mcap", "joints_points_mcap", joints_points)

    joints_pose = schedule([
        ("/joint_states", "sensor_msgs/msg/JointState", joint_state),
        ("/vrpn_mocap/flange/pose", "geometry_msgs/msg/PoseStamped",
         lambda ns: pose_stamped(ns, "world")),
        ("/chatter", "std_msgs/msg/String", lambda ns: {"data": "hello"}),
    ], 10)
    write_mcap(HERE / "joints_pose_zstd.mcap", CompressionType.ZSTD, joints_pose)
    record(bags, "joints_pose_zstd", "mcap", "joints_pose_zstd.mcap", joints_pose)

    tf = schedule([
        ("/tf", "tf2_msgs/msg/TFMessage", lambda ns: {"transforms": [
            transform_stamped(ns, "world", "flange_mocap"),
            transform_stamped(ns, "world", "base_link")]}),
        ("/flange/transform", "geometry_msgs/msg/TransformStamped",
         lambda ns: transform_stamped(ns, "world", "flange_mocap")),
    ], 10)
    write_mcap(HERE / "tf_lz4.mcap", CompressionType.LZ4, tf)
    record(bags, "tf_lz4", "mcap", "tf_lz4.mcap", tf)

    frame_numbers = iter(range(1000, 2000))
    markers = schedule([
        ("/markers", "mocap4r2_msgs/msg/Markers", lambda ns: mocap_markers(ns, next(frame_numbers))),
        ("/marker_array", "visualization_msgs/msg/MarkerArray", marker_array),
        ("/big_endian/point", "geometry_msgs/msg/PointStamped",
         lambda ns: point_stamped(ns, "mocap")),
    ], 8)
    write_rosbags(HERE / "markers_db3", StoragePlugin.SQLITE3, markers,
                  big_endian_topics={"/big_endian/point"})
    record(bags, "markers_db3", "sqlite3", "markers_db3", markers)

    # A PointStamped whose definition is not the standard one (a Point32 point): refused.
    differs = schedule([
        ("/mocap/m1", "geometry_msgs/msg/PointStamped",
         lambda ns: {"header": {"stamp": stamp(ns), "frame_id": "mocap"},
                     "point": {"x": 1.0, "y": 2.0, "z": 3.0}}),
    ], 3)
    schema = ("std_msgs/Header header\ngeometry_msgs/Point32 point\n" + "=" * 80 +
              "\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n" +
              "=" * 80 + "\nMSG: geometry_msgs/Point32\nfloat32 x\nfloat32 y\nfloat32 z\n")
    write_mcap(HERE / "schema_differs.mcap", CompressionType.NONE, differs,
               schemas={"geometry_msgs/msg/PointStamped": schema})

    points_rows, pose_rows, tf_rows = calib_take()
    write_rosbags(HERE / "calib_points_db3", StoragePlugin.SQLITE3, points_rows,
                  empty_topics=[("/mocap/lost", "geometry_msgs/msg/PointStamped")])
    write_mcap(HERE / "calib_pose_zstd.mcap", CompressionType.ZSTD, pose_rows)
    write_rosbags(HERE / "calib_tf_mcap", StoragePlugin.MCAP, tf_rows)
    jump, out_of_order = clock_takes(points_rows)
    write_mcap(HERE / "clock_jump.mcap", CompressionType.NONE, jump)
    write_mcap(HERE / "clock_out_of_order.mcap", CompressionType.LZ4, out_of_order)

    (HERE / "expected.json").write_text(json.dumps({"bags": bags}, separators=(",", ":")) + "\n")


if __name__ == "__main__":
    main()
