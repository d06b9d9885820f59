#!/usr/bin/env python3
"""Writes the ROS 2 bags of tests/rosbag.rs with writers that are not axiscal's: `rosbags`
(rosbag2 folders, SQLite3 and MCAP storage, and its CDR serializer, big-endian too) and
Foxglove's `mcap` with `mcap-ros2-support` (single MCAP files with zstd or lz4 chunks). The
values come from a seeded generator and are written to expected.json as well, every float as
the bits of its IEEE 754 double so that the tests compare them exactly.

Regenerate (from the repository root, after .ci/setup):
    rm -rf tests/data/rosbag/*/ tests/data/rosbag/*.mcap
    target/python-tools/bin/python tests/data/rosbag/make_bags.py
"""

import json
import random
import struct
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


def write_rosbags(path, plugin, rows, big_endian_topics=()):
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        connections = {}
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


def main():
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

    (HERE / "expected.json").write_text(json.dumps({"bags": bags}, separators=(",", ":")) + "\n")


if __name__ == "__main__":
    main()
