#!/usr/bin/env python3
"""Independent geometry of the vendored robot mesh files, for tests that check where each
part of a mesh is (mesh-loader's own output, and the pixels axiscal draws).

For every file named below this writes FILE.geometry.json beside it, in the file's own frame:
COLLADA through pycollada (every node transform, parent to child, and the <unit> scale
applied; <up_axis> NOT applied, because published robot meshes that declare Y_UP are still
authored in the URDF's frame), binary STL through struct on the documented layout (80-byte
header, u32 count, 50 bytes a triangle), never looking at whether the header says "solid".
Nothing here shares code with mesh-loader.

Per part (a COLLADA <geometry>, in document order of its <instance_geometry>; the one
solid of an STL):
  triangles        how many triangles
  bbox_min/max     bounding box of the triangles' corners
  centroid         mean of the triangles' corners (3 per triangle); mesh-loader stores
                   COLLADA and STL vertices once per triangle corner, so this is the mean of
                   its vertex positions for that part
  triangle_sets    (COLLADA) the triangles of each of the part's primitives (<triangles>,
                   <polylist>, ...), in document order: a <geometry> may hold several
  area             surface area
  surface_points   centres of the part's 8 largest triangles: points ON the part's surface,
                   where a render must show that part unless something is in front of it
  spread_points    centres of 24 triangles spread over the part in document order (every
                   k-th of the triangles at least as large as the part's median one): more
                   points on its surface, from all of it, not only where its largest
                   triangles are (tests/published_meshes.rs probes them)
and the same box, centroid and triangle count over the whole file. A COLLADA file's record
also counts its <geometry> elements and names those without a triangle (no part is made of
them; mesh-loader, patched, makes none either).

Usage:  python3 make_geometry.py            (from anywhere; files are relative to this folder)
Needs:  numpy, pycollada (pip install numpy pycollada); tested with numpy 2.4.6, pycollada 0.9.3.
"""

import hashlib
import json
import os
import struct
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

FILES = [
    "example-robot-data/robots/ur_description/meshes/ur3/visual/wrist1.dae",
    "example-robot-data/robots/panda_description/meshes/visual/link4.dae",
    "example-robot-data/robots/solo_description/meshes/stl/with_foot/solo_foot.stl",
    "example-robot-data/robots/anymal_b_simple_description/meshes/hip/anymal_hip_l.dae",
]

SURFACE_POINTS = 8
SPREAD_POINTS = 24


def summary(tris):
    """tris: (n, 3, 3) float64 array of triangle corners."""
    corners = tris.reshape(-1, 3)
    cross = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    areas = 0.5 * np.linalg.norm(cross, axis=1)
    largest = np.argsort(-areas, kind="stable")[:SURFACE_POINTS]
    large = np.flatnonzero(areas >= np.median(areas))
    spread = large[np.linspace(0, len(large) - 1, min(SPREAD_POINTS, len(large))).astype(int)]
    return {
        "triangles": int(len(tris)),
        "bbox_min": corners.min(axis=0).tolist(),
        "bbox_max": corners.max(axis=0).tolist(),
        "centroid": corners.mean(axis=0).tolist(),
        "area": float(areas.sum()),
        "surface_points": tris[largest].mean(axis=1).tolist(),
        "spread_points": tris[spread].mean(axis=1).tolist(),
    }


def collada_parts(path):
    import collada  # pycollada

    dae = collada.Collada(path, ignore=[collada.common.DaeUnsupportedError])
    unit = float(dae.assetInfo.unitmeter or 1.0)
    up_axis = str(dae.assetInfo.upaxis).split(".")[-1]
    parts = []
    # BoundGeometry: pycollada walks the scene graph and multiplies every node's transform
    # (parent times child) into the geometry's vertices.
    for bound in dae.scene.objects("geometry"):
        tris = []
        sets = []
        for prim in bound.primitives():
            if not isinstance(prim, collada.triangleset.BoundTriangleSet):
                prim = prim.triangleset()
            if len(prim.vertex_index) == 0:
                continue
            tris.append(np.asarray(prim.vertex, dtype=np.float64)[prim.vertex_index])
            sets.append(len(prim.vertex_index))
        if not tris:
            continue
        tris = np.concatenate(tris) * unit
        part = {"geometry": bound.original.id, "node_transform": None, "triangle_sets": sets}
        part.update(summary(tris))
        parts.append((part, tris))
    # The node transform of each instance, for the record (row-major 4x4, unit not applied).
    for part, _ in parts:
        part["node_transform"] = node_transforms(dae).get(part["geometry"])
    # Every <geometry> of the library, and those that hold no triangle at all (Blender writes
    # an empty <mesh> for an object without faces): those are no part.
    empty = [g.id for g in dae.geometries if sum(len(p) for p in g.primitives) == 0]
    meta = {
        "format": "COLLADA",
        "unit_meter": unit,
        "up_axis": up_axis,
        "geometries": len(dae.geometries),
        "geometries_without_triangles": empty,
    }
    return meta, parts


def node_transforms(dae):
    out = {}

    def walk(node, m):
        m = m @ np.asarray(node.matrix, dtype=np.float64)
        for child in node.children:
            if hasattr(child, "children"):
                walk(child, m)
            elif hasattr(child, "geometry"):
                out[child.geometry.id] = m.tolist()

    for node in dae.scene.nodes:
        walk(node, np.eye(4))
    return out


def stl_parts(path):
    data = open(path, "rb").read()
    if len(data) < 84:
        raise ValueError(f"{path}: too small for a binary STL")
    n = struct.unpack_from("<I", data, 80)[0]
    if 84 + 50 * n != len(data):
        raise ValueError(f"{path}: not a binary STL of {n} triangles ({len(data)} bytes)")
    rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    tris = np.frombuffer(data, dtype=rec, count=n, offset=84)["v"].astype(np.float64)
    header = data[:80]
    part = {"solid": header.split(b"\0")[0].decode("ascii", "replace").rstrip()}
    part.update(summary(tris))
    meta = {
        "format": "binary STL",
        "header_starts_with_solid": header.startswith(b"solid"),
        "triangle_count_field": n,
    }
    return meta, [(part, tris)]


def main():
    versions = {"numpy": np.__version__, "python": sys.version.split()[0]}
    try:
        import collada

        versions["pycollada"] = getattr(collada, "__version__", "?")
    except ImportError:
        pass
    for rel in FILES:
        path = os.path.join(HERE, rel)
        data = open(path, "rb").read()
        if path.lower().endswith(".dae"):
            meta, parts = collada_parts(path)
        else:
            meta, parts = stl_parts(path)
        every = np.concatenate([t for _, t in parts])
        out = {
            "file": rel.split("/", 1)[1],
            "source": rel.split("/", 1)[0],
            "bytes": len(data),
            "sha256": hashlib.sha256(data).hexdigest(),
            "made_by": "tests/data/robots/make_geometry.py",
            "tools": versions,
            "frame": "the file's own frame: node transforms and <unit> applied, up_axis not applied",
        }
        out.update(meta)
        out["whole"] = summary(every)
        out["parts"] = [p for p, _ in parts]
        with open(path + ".geometry.json", "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")
        print(f"{rel}: {len(parts)} parts, {len(every)} triangles")


if __name__ == "__main__":
    main()
