#!/usr/bin/env python3
"""Writes the fuzzing seed corpus (tests/fuzz/seeds/{obj,ply,gltf}/): tiny valid and invalid files.

Run from anywhere: python3 tests/fuzz/make_seeds.py. The files are committed; this script only
documents how the binary ones were made. Regression inputs found by the fuzzers are added by hand
as seeds/<format>/regress_*.
"""
import base64
import json
import os
import struct

here = os.path.dirname(os.path.abspath(__file__))


def write(fmt, name, data):
    d = os.path.join(here, "seeds", fmt)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


SQUARE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
write("obj", "quad.obj", SQUARE + "f 1 2 3 4\n")
write("obj", "tri_vt_vn.obj", SQUARE + "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/2/1\n")
write("obj", "vt_only.obj", SQUARE + "vt 0 0\nvt 1 1\nf 1/1 2/2 3/1\n")
write("obj", "vn_only.obj", SQUARE + "vn 0 0 1\nf 1//1 2//1 3//1 4//1\n")
write("obj", "negative.obj", SQUARE + "f -4 -3 -2 -1\nv 2 2 2\nf -1 -2 -3\n")
write("obj", "crlf_continuation.obj", "# c\r\nmtllib a.mtl\r\no x\r\ng y\r\ns 1\r\nv 0 0 0 1\r\nv 1 \\\r\n0 0\r\nv 0 1 0 1 0 0\r\nusemtl red\r\nf 1 2 3\r\nl 1 2\r\np 1\r\n")
write("obj", "usemtl.obj", SQUARE + "f 1 2 3\nusemtl a\nf 1 3 4\nusemtl b\nf 2 3 4\nusemtl a\nf 1 2 4\n")
write("obj", "forward.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")
write("obj", "bad_index0.obj", SQUARE + "f 0 1 2\n")
write("obj", "bad_nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n")
write("obj", "bad_mixed.obj", SQUARE + "vt 0 0\nf 1/1 2/1 3/1\nf 1 2 3\n")
write("obj", "bad_range.obj", SQUARE + "f 1 2 7\nf -9 1 2\n")
write("obj", "bad_number.obj", "v 1e 0 0\nv 1.5.5 0 0\n")

HEADER = ("ply\nformat {fmt} 1.0\ncomment seed\nelement vertex 4\nproperty float x\nproperty float y\n"
          "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
          "property float s\nproperty float t\nelement junk 1\nproperty list uchar short j\n"
          "element face 2\nproperty list uchar {it} vertex_indices\nproperty uchar flags\nend_header\n")
verts = [(0, 0, 0, 0, 0, 1, 0, 0), (1, 0, 0, 0, 0, 1, 1, 0), (1, 1, 0, 0, 0, 1, 1, 1), (0, 1, 0, 0, 0, 1, 0, 1)]
faces = [(0, 1, 2, 3), (0, 2, 3)]
ascii = HEADER.format(fmt="ascii", it="int")
ascii += "".join(" ".join(str(c) for c in v) + "\n" for v in verts)
ascii += "2 5 -5\n"
ascii += "".join(f"{len(f)} " + " ".join(map(str, f)) + " 0\n" for f in faces)
write("ply", "ascii.ply", ascii)
for order, fmt, name in (("<", "binary_little_endian", "le"), (">", "binary_big_endian", "be")):
    for it, code in (("int", "i"), ("ushort", "H"), ("uint", "I"), ("uchar", "B")):
        data = HEADER.format(fmt=fmt, it=it).encode()
        for v in verts:
            data += struct.pack(order + "8f", *v)
        data += struct.pack(order + "Bhh", 2, 5, -5)
        for f in faces:
            data += struct.pack(order + "B" + code * len(f) + "B", len(f), *f, 0)
        write("ply", f"binary_{name}_{it}.ply", data)
lie = HEADER.format(fmt="binary_little_endian", it="int").replace("vertex 4", "vertex 1000000000000")
write("ply", "bad_lying_count.ply", lie.encode() + b"\0" * 64)
write("ply", "bad_truncated.ply", (HEADER.format(fmt="binary_little_endian", it="int").encode()
                                   + struct.pack("<8f", *verts[0]) * 4 + struct.pack("<Bhh", 2, 5, -5)
                                   + struct.pack("<Bii", 4, 0, 1)))

positions = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
indices = struct.pack("<3H", 0, 1, 2) + b"\0\0"
buf = positions + indices


def gltf(uri):
    return {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"translation": [1, 2, 3], "children": [1]}, {"mesh": 0, "scale": [2, 2, 2]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
        "buffers": [dict({"byteLength": len(buf)}, **({"uri": uri} if uri else {}))],
    }


embedded = gltf("data:application/octet-stream;base64," + base64.b64encode(buf).decode())
write("gltf", "embedded.gltf", json.dumps(embedded))
noindex = dict(embedded)
noindex["meshes"] = [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 4}]}]
del noindex["scene"], noindex["scenes"]
write("gltf", "noscene_noindex.gltf", json.dumps(noindex))
j = json.dumps(gltf(None)).encode()
j += b" " * (-len(j) % 4)
b = buf + b"\0" * (-len(buf) % 4)
glb = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(j) + 8 + len(b))
glb += struct.pack("<I", len(j)) + b"JSON" + j + struct.pack("<I", len(b)) + b"BIN\0" + b
write("gltf", "triangle.glb", glb)
bad = gltf("data:application/octet-stream;base64," + base64.b64encode(buf).decode())
bad["accessors"][0]["count"] = 3000
write("gltf", "bad_count.gltf", json.dumps(bad))
write("gltf", "bad_json.gltf", '{"asset": {"version": "2.0"}, "meshes": [')
