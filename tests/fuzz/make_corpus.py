#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets into tests/fuzz/corpus/<target>/.

Seeds are small valid files cut from the repository's own fixtures (tests/data, resources/) plus
hand-made edge cases. Re-run after changing a fixture: python3 tests/fuzz/make_corpus.py
Cloud and pool seeds start with the target's selector byte (see each fuzz_*.cpp).
"""
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(HERE, "corpus")

# fuzz_cloud_io selector: bits 0-1 file name (.pcd .ply .obj none), bit 2 loadMesh, bit 3 mm.
PCD, PLY, OBJ, NONE, MESH, MM = 0, 1, 2, 3, 4, 8


def write(target, name, data):
    os.makedirs(os.path.join(OUT, target), exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(OUT, target, name), "wb") as f:
        f.write(data)


def cloud(name, selector, content):
    if isinstance(content, str):
        content = content.encode()
    write("fuzz_cloud_io", name, bytes([selector]) + content)


def krylon_points(n):
    """The first n points (x, y, z) of tests/data/krylon.pcd (ascii)."""
    pts = []
    with open(os.path.join(ROOT, "tests", "data", "krylon.pcd")) as f:
        data = False
        for line in f:
            if data:
                v = line.split()
                pts.append((float(v[0]), float(v[1]), float(v[2])))
                if len(pts) == n:
                    break
            elif line.startswith("DATA"):
                data = True
    return pts


def ycb_mesh(path, max_vertices):
    """Vertices (x y z nx ny nz r g b) of a YCB binary PLY and the faces using only the first
    max_vertices of them."""
    with open(path, "rb") as f:
        blob = f.read()
    end = blob.index(b"end_header\n") + len(b"end_header\n")
    header = blob[:end].decode().split("\n")
    nv = int([l for l in header if l.startswith("element vertex")][0].split()[2])
    nf = int([l for l in header if l.startswith("element face")][0].split()[2])
    vsize = 6 * 4 + 3
    verts = [struct.unpack_from("<6f3B", blob, end + i * vsize) for i in range(nv)]
    off = end + nv * vsize
    faces = []
    for _ in range(nf):
        k = blob[off]
        idx = struct.unpack_from("<%di" % k, blob, off + 1)
        off += 1 + 4 * k
        if all(i < max_vertices for i in idx):
            faces.append(idx)
    return verts[:max_vertices], faces


def pcd_header(fields, sizes, types, width, height, encoding, points=None):
    points = width * height if points is None else points
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            "FIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %d\nHEIGHT %d\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n" %
            (" ".join(fields), " ".join(map(str, sizes)), " ".join(types),
             " ".join("1" * len(fields)), width, height, points, encoding))


def lzf_literal(data):
    """LZF stream made only of literal runs (control byte = run length - 1, at most 32)."""
    out = bytearray()
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def clouds():
    pts = krylon_points(24)
    xyz = ("x", "y", "z")
    body = "".join("%.6f %.6f %.6f\n" % p for p in pts)
    cloud("krylon_ascii.pcd", PCD, pcd_header(xyz, (4, 4, 4), "FFF", len(pts), 1, "ascii") + body)
    binary = b"".join(struct.pack("<3f", *p) for p in pts)
    cloud("krylon_binary.pcd", PCD,
          pcd_header(xyz, (4, 4, 4), "FFF", len(pts), 1, "binary").encode() + binary)
    # binary_compressed stores fields one after another (all x, then all y, then all z).
    soa = b"".join(struct.pack("<%df" % len(pts), *[p[k] for p in pts]) for k in range(3))
    packed = lzf_literal(soa)
    cloud("krylon_compressed.pcd", PCD,
          pcd_header(xyz, (4, 4, 4), "FFF", len(pts), 1, "binary_compressed").encode() +
          struct.pack("<II", len(packed), len(soa)) + packed)
    # Organized 4 x 3 with NaNs (a depth image's holes), with rgb and label fields.
    rows = []
    for i, p in enumerate(pts[:12]):
        x, y, z = ("nan", "nan", "nan") if i % 5 == 0 else ("%.6f" % p[0], "%.6f" % p[1],
                                                           "%.6f" % p[2])
        rows.append("%s %s %s %d %d\n" % (x, y, z, 0x00FF8040, i % 3))
    cloud("organized_nan_label.pcd", PCD,
          pcd_header(("x", "y", "z", "rgb", "label"), (4, 4, 4, 4, 4), "FFFUU", 4, 3, "ascii") +
          "".join(rows))
    cloud("millimetres.pcd", PCD | MM,
          pcd_header(xyz, (4, 4, 4), "FFF", 3, 1, "ascii") + "10 20 30\n-10 5 0\n40 40 40\n")
    # Edge cases: header only, truncated binary, POINTS disagreeing, no xyz, all NaN, huge sizes.
    cloud("header_only.pcd", PCD, pcd_header(xyz, (4, 4, 4), "FFF", 5, 1, "binary"))
    cloud("truncated.pcd", PCD,
          pcd_header(xyz, (4, 4, 4), "FFF", len(pts), 1, "binary").encode() + binary[:50])
    cloud("points_mismatch.pcd", PCD, pcd_header(xyz, (4, 4, 4), "FFF", 3, 1, "ascii", 7) + body)
    cloud("no_xyz.pcd", PCD, pcd_header(("a", "b"), (4, 4), "FF", 2, 1, "ascii") + "1 2\n3 4\n")
    cloud("all_nan.pcd", PCD, pcd_header(xyz, (4, 4, 4), "FFF", 2, 1, "ascii") +
          "nan nan nan\nnan nan nan\n")
    cloud("huge_size.pcd", PCD,
          pcd_header(xyz, (4, 4, 4000000000), "FFF", 1, 1, "binary").encode() + binary[:12])
    cloud("no_extension_pcd", NONE, pcd_header(xyz, (4, 4, 4), "FFF", 2, 1, "ascii") +
          "0 0 0\n0.1 0.1 0.1\n")

    verts, faces = ycb_mesh(
        os.path.join(ROOT, "resources", "samples", "objects", "ycb", "061_foam_brick.ply"), 40)
    props = ("property float x\nproperty float y\nproperty float z\nproperty float nx\n"
             "property float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\n"
             "property uchar blue\n")
    head = "ply\nformat binary_little_endian 1.0\nelement vertex %d\n" % len(verts) + props
    vblob = b"".join(struct.pack("<6f3B", *v) for v in verts)
    cloud("foam_brick_points.ply", PLY, (head + "end_header\n").encode() + vblob)
    fblob = b"".join(struct.pack("<B%di" % len(f), len(f), *f) for f in faces)
    mesh = (head + "element face %d\nproperty list uchar int vertex_indices\nend_header\n" %
            len(faces)).encode() + vblob + fblob
    cloud("foam_brick_mesh.ply", PLY, mesh)
    cloud("foam_brick_mesh_load.ply", PLY | MESH, mesh)
    ascii_ply = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                 "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
                 "end_header\n0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n3 0 1 2\n3 0 1 3\n")
    cloud("tetra_ascii.ply", PLY | MESH, ascii_ply)
    cloud("tetra_bad_index.ply", PLY | MESH, ascii_ply.replace("3 0 1 3\n", "3 0 1 9\n"))
    cloud("points_ascii.ply", PLY,
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
          "property float z\nend_header\n0 0 0\n0.1 0 0\n0 0.1 0\n")
    be = ("ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\n"
          "property double y\nproperty double z\nend_header\n").encode() + struct.pack(
              ">6d", 0, 0, 0, 0.1, 0.2, 0.3)
    cloud("points_big_endian.ply", PLY, be)
    cloud("truncated.ply", PLY, (head + "end_header\n").encode() + vblob[:30])
    cloud("not_a_cloud.ply", PLY, b"\x89PNG\r\n\x1a\n" + b"\0" * 16)
    with open(os.path.join(ROOT, "resources", "samples", "objects", "koala",
                           "koala_low_resolution.obj")) as f:
        lines = f.read().split("\n")
    vlines = [l for l in lines if l.startswith("v ")][:30]
    flines = [l for l in lines if l.startswith("f ")]
    keep = []
    for l in flines:
        idx = [int(t.split("/")[0]) for t in l.split()[1:]]
        if all(0 < i <= len(vlines) for i in idx):
            keep.append(l)
    obj = "\n".join(vlines + (keep or ["f 1 2 3"])) + "\n"
    cloud("koala_piece.obj", OBJ, obj)
    cloud("koala_piece_mesh.obj", OBJ | MESH, obj)
    cloud("no_faces.obj", OBJ, "v 0 0 0\nv 1 0 0\n")


def pools():
    # A frame: approach straight down, closing along x, axis = approach x closing.
    grasps = [{"id": 0, "position": [0.01, -0.45, 0.05], "quaternion_wxyz": [0.5, 0.5, -0.5, 0.5],
               "approach": [0, 0, -1], "closing": [1, 0, 0], "axis": [0, -1, 0], "width": 0.04,
               "score": 0.25, "antipodal": 0.9, "reachable": True, "approach_angle_rad": 0.0,
               "config_distance_rad": 1.5, "source": "pool"},
              {"id": 7, "position": [0.0, -0.4, 0.1], "quaternion_wxyz": [1, 0, 0, 0],
               "width": 0.02, "reachable": False}]
    doc = {"units": "m", "grasps": grasps,
           "stats": {"sampled": 800, "feasible": 240, "kept": 2, "time_ms": 12.5}}
    write("fuzz_grasp_pool_io", "pool.json", b"\0" + json.dumps(doc, indent=1).encode())
    write("fuzz_grasp_pool_io", "empty_grasps.json", b"\0" + b'{"grasps": []}')
    write("fuzz_grasp_pool_io", "duplicate_id.json",
          b"\0" + json.dumps({"grasps": [grasps[1], grasps[1]]}).encode())
    write("fuzz_grasp_pool_io", "not_json.json", b"\0" + b'{"grasps": [ {"id": 1,')
    cols = ("id,position_x,position_y,position_z,quaternion_w,quaternion_x,quaternion_y,"
            "quaternion_z,approach_x,approach_y,approach_z,closing_x,closing_y,closing_z,axis_x,"
            "axis_y,axis_z,width,score,antipodal,reachable,approach_angle_rad,"
            "config_distance_rad,source")
    csv = (cols + "\n0,0.01,-0.45,0.05,0.5,0.5,-0.5,0.5,0,0,-1,1,0,0,0,-1,0,0.04,0.25,0.9,true,"
           "0,1.5,pool\n")
    write("fuzz_grasp_pool_io", "pool.csv", b"\1" + csv.encode())
    write("fuzz_grasp_pool_io", "quaternion_only.csv",
          b"\1" + b"# from another tool\nid,position_x,position_y,position_z,width,quaternion_w,"
          b"quaternion_x,quaternion_y,quaternion_z\n3, 0, -0.4, 0.1, 0.03, 1, 0, 0, 0\r\n")
    write("fuzz_grasp_pool_io", "short_row.csv", b"\1" + (cols + "\n0,1,2\n").encode())


def studies():
    with open(os.path.join(ROOT, "resources", "studies", "sample_study.yaml"), "rb") as f:
        write("fuzz_study_definition", "sample_study.yaml", f.read())
    write("fuzz_study_definition", "minimal.yaml",
          "palpate_study: 1\ntitle: t\nobjects:\n  - name: box\n    capture: camera\nparticipants:\n"
          "  - id: P01\n")
    # box.obj is created in the scratch folder by the fuzz target.
    write("fuzz_study_definition", "mesh.yaml",
          "palpate_study: 1\ntitle: mesh\nobjects:\n  - {name: box, mesh: box.obj, abbreviation: bx}\n"
          "  - {name: cam, capture: camera}\nparticipants:\n  - id: P01\n    object_order: [cam, box]\n"
          "  - {id: S1, kind: scripted, script: policy, pilot: true}\n"
          "pose_randomization: {table_centre_m: [0, -0.45, 0], x_range_m: 0.1, yaw_range_deg: 90}\n")
    write("fuzz_study_definition", "flow_style.yaml",
          "{palpate_study: 1, title: 'flow', seed: 7, objects: [{name: a, capture: camera}, {name: b, capture: camera},"
          " {name: c, mesh: box.obj}],"
          " participants: [{id: P1}, {id: P2, kind: scripted, script: policy}],"
          " conditions: [algorithm, random], counterbalance: none,"
          " method: {saliency: {sigma: 0.005}, list: [1, 2.5, x]}}\n")
    write("fuzz_study_definition", "anchors.yaml",
          "base: &b {name: a, capture: camera}\npalpate_study: 1\ntitle: t\nobjects: [*b]\n"
          "participants: [{id: P1}]\n")
    # The wrist camera's section (docs/camera.md "In a study file"), inline only: the fuzz
    # target's scratch folder has no camera or pose files.
    write("fuzz_study_definition", "camera.yaml",
          "palpate_study: 1\ntitle: cam\nbackend: real\n"
          "backend_params: {external: {perception: kinova}}\n"
          "camera:\n  host: rtsp://192.168.1.10\n"
          "  depth: {width: 480, height: 270, fx: 360.013, fy: 360.013, cx: 243.872, cy: 137.922,"
          " min_range_m: 0.18, max_range_m: 3.0}\n"
          "  color: {width: 1280, height: 720, fx: 1301.2, fy: 1300.8, cx: 633.5, cy: 361.0,"
          " distortion: [0.11, -0.23, 0.0004, -0.0011, 0.09]}\n"
          "  depth_in_color_m: [-0.0195, -0.005, 0]\n"
          "  base_from_camera: [1, 0, 0, 0.4, 0, -1, 0, 0, 0, 0, -1, 0.6, 0, 0, 0, 1]\n"
          "  frames: 5\n  timeout_s: 10\n"
          "objects:\n  - {name: mug, abbreviation: mug, capture: camera}\n"
          "participants:\n  - id: P01\n")
    write("fuzz_study_definition", "bad_syntax.yaml", "title: [unclosed\nobjects: {\n")
    write("fuzz_study_definition", "complex_key.yaml",
          "? [a, b]\n: 1\ntitle: t\n")


def modbus():
    # Frames from the Hand-E manual (docs/method.md "Hardware facts"), and replies built like them.
    def crc(b):
        c = 0xFFFF
        for x in b:
            c ^= x
            for _ in range(8):
                c = (c >> 1) ^ 0xA001 if c & 1 else c >> 1
        return bytes(b) + bytes([c & 0xFF, c >> 8])
    clear = bytes.fromhex("091003E8000306000000000000") + bytes.fromhex("7330")
    activate = bytes.fromhex("091003E8000306010000000000") + bytes.fromhex("72E1")
    status = bytes.fromhex("090307D00003") + bytes.fromhex("040E")
    write("fuzz_modbus_rtu", "clear.bin", clear)
    write("fuzz_modbus_rtu", "activate.bin", activate)
    write("fuzz_modbus_rtu", "read_status.bin", status)
    write("fuzz_modbus_rtu", "stream.bin", clear + status + activate + status)
    write("fuzz_modbus_rtu", "status_reply.bin", crc([9, 3, 6, 0xF9, 0, 0, 0x80, 0x80, 0x10]))
    write("fuzz_modbus_rtu", "exception_reply.bin", crc([9, 0x83, 2]))
    write("fuzz_modbus_rtu", "bad_crc.bin", status[:-1] + b"\0")
    write("fuzz_modbus_rtu", "garbage_then_frame.bin", b"\x09\x2b\x00" + status)
    write("fuzz_modbus_rtu", "count_mismatch.bin", crc([9, 0x10, 3, 0xE8, 0, 2, 6, 0, 0, 0, 0, 0,
                                                         0]))


def execution_files():
    # fuzz_execution_files selector: byte 0 even = probe file, odd = plan.json
    # (docs/external_runner.md).
    frame = [[0.0] * 18 for _ in range(10)]
    frame[4][7] = 3.5
    ok = {"format": "palpate probe 2", "study_id": "S0123456789abcdef", "trial_id": "T5",
          "grasp_id": 12, "outcome": "ok", "squeezed_width_m": 0.0398, "pressure_unit": "kPa",
          "pads": [{"finger": k, "frames": [{"t_s": 12.41, "pressure_kpa": frame},
                                            {"t_s": 12.42, "pressure_kpa": frame}]}
                   for k in (0, 1)],
          "device": {"outcome": "contact", "timings_ms": []}}
    write("fuzz_execution_files", "probe_ok.json", b"\0" + json.dumps(ok).encode())
    fault = {"format": "palpate probe 2", "study_id": "", "trial_id": "", "grasp_id": 31,
             "outcome": "fault",
             "fault": {"step": "pre_grasp", "message": "arm: ACTION_ABORT (protective stop)"},
             "squeezed_width_m": 0.0, "pressure_unit": "kPa",
             "pads": [{"finger": 0, "frames": []}, {"finger": 1, "frames": []}]}
    write("fuzz_execution_files", "probe_fault.json", b"\0" + json.dumps(fault).encode())
    eye = [1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0]
    grasp = [1.0, 0, 0, 0.4, 0, 1.0, 0, 0.1, 0, 0, 1.0, 0.05, 0, 0, 0, 1.0]
    plan = {"format": "palpate plan 2", "study_id": "S0123456789abcdef", "trial_id": "T5",
            "trial": 5, "participant": "P01",
            "object": "mug", "trial_index": 0,
            "capture": {"source": "sim", "base_from_camera": eye},
            "frames_per_pad": 10, "probes_dir": "/data/study.study/execution/trial_5/probes",
            "pad": {"rows": 10, "cols": 18, "unit": "kPa", "full_scale_kpa": 34.473786,
                    "max_accepted_kpa": 36.1974753},
            "grasps": [{"order": 0, "grasp_id": 12, "conditions": ["algorithm", "random"],
                        "base_from_grasp": grasp, "base_from_pre_grasp": grasp,
                        "base_from_retreat": grasp, "width_m": 0.04, "open_width_m": 0.05,
                        "squeeze_m": 0.0, "force_n": 20.0, "seed": "7",
                        "probe_file": "probe_12.json"}]}
    write("fuzz_execution_files", "plan.json", b"\1" + json.dumps(plan).encode())
    # Hostile shapes (docs/robustness.md): nesting far past the readers' limit (it overflowed the
    # stack in nlohmann's copy before the limit), also inside the free-form "device" field, and a
    # key given twice (the last one won). Each fits libFuzzer's -max_len of scripts/fuzz.
    depth = 30000
    write("fuzz_execution_files", "probe_depth_bomb_arrays.json",
          b"\0" + b"[" * depth + b"]" * depth)
    write("fuzz_execution_files", "plan_depth_bomb_objects.json",
          b"\1" + b'{"a":' * (depth // 3) + b"0" + b"}" * (depth // 3))
    deep_device = json.dumps(dict(ok, device="@")).encode()
    write("fuzz_execution_files", "probe_deep_device.json",
          b"\0" + deep_device.replace(b'"@"', b"[" * depth + b"]" * depth))
    dup = json.dumps(ok).encode().replace(b'"grasp_id": 12', b'"grasp_id": 99999, "grasp_id": 12')
    write("fuzz_execution_files", "probe_duplicate_key.json", b"\0" + dup)
    dup_plan = json.dumps(plan).encode().replace(b'"trial": 5', b'"trial": 5, "trial": 6')
    write("fuzz_execution_files", "plan_duplicate_key.json", b"\1" + dup_plan)


if __name__ == "__main__":
    clouds()
    pools()
    studies()
    modbus()
    execution_files()
