# Blender as an independent glTF player: imports FILE.glb with Blender's own
# importer (bpy.ops.import_scene.gltf, default options), plays its animation
# and reads every vertex of the evaluated mesh (shape keys, armature and
# object transforms applied) at every keyframe, then compares with FILE.pc2
# written by mpca-dec.
#   blender -b --factory-startup --python-exit-code 2 --python blender_play.py -- \
#       FILE.glb FILE.pc2 [TOLERANCE] [--frames N] [--per-frame] [--unclamp]
# Prints the max error over the PC2's bounding-box diagonal; exits 1 above
# TOLERANCE (default 1e-4), 2 when the file cannot be compared. --unclamp
# (diagnosis) widens every shape key's slider to Blender's [-10, 10].
#
# What the importer does that the comparison undoes:
#   - glTF +Y up becomes Blender +Z up: (x, y, z) -> (x, -z, y); mapped back;
#   - keyframe time t becomes frame t * scene.render.fps (the scene's integer
#     rate, read at import): the scene rate is set to the file's before
#     import, and each keyframe is evaluated at exactly t * fps (whole frame
#     plus subframe), so no frame rate has to match;
#   - a primitive's vertices are the ones its indices use, in index order
#     (numpy.unique): the map is rebuilt from the .glb's own indices, and
#     checked against the rest positions.
import json
import struct
import sys

import bpy
import numpy as np

# Debian 12's Blender 3.4 importer uses np.bool, which numpy 1.24 (Debian's)
# removed: without this alias every import of a mesh fails in
# set_poly_smoothing. It only picks flat or smooth shading.
if "bool" not in np.__dict__:
    np.bool = bool


def fail(message):
    print("blender_play: " + message, file=sys.stderr)
    sys.exit(2)


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    frames_limit, per_frame, unclamp, rest = None, False, False, []
    i = 0
    while i < len(argv):
        if argv[i] == "--frames":
            frames_limit = int(argv[i + 1])
            i += 2
            continue
        if argv[i] == "--per-frame":
            per_frame = True
        elif argv[i] == "--unclamp":
            unclamp = True
        else:
            rest.append(argv[i])
        i += 1
    if len(rest) < 2:
        fail("usage: blender -b --python blender_play.py -- FILE.glb FILE.pc2 [TOLERANCE] [--frames N] [--per-frame] [--unclamp]")
    tolerance = float(rest[2]) if len(rest) > 2 else 1e-4
    return rest[0], rest[1], tolerance, frames_limit, per_frame, unclamp


def read_pc2(path):
    with open(path, "rb") as f:
        b = f.read()
    if b[:11] != b"POINTCACHE2":
        fail(path + ": not a PC2 file")
    _version, points, _start, _rate, samples = struct.unpack_from("<iiffi", b, 12)
    data = np.frombuffer(b, dtype="<f4", count=points * samples * 3, offset=32)
    return data.reshape(samples, points, 3).astype(np.float64)


class Glb:
    """Just enough of a .glb reader for the keyframe times and the indices."""

    def __init__(self, path):
        with open(path, "rb") as f:
            b = f.read()
        magic, _version, _length = struct.unpack_from("<4sII", b, 0)
        if magic != b"glTF":
            fail(path + ": not a .glb")
        offset, self.doc, self.bin = 12, None, b""
        while offset < len(b):
            size, kind = struct.unpack_from("<I4s", b, offset)
            chunk = b[offset + 8:offset + 8 + size]
            if kind == b"JSON":
                self.doc = json.loads(chunk)
            elif kind == b"BIN\0":
                self.bin = chunk
            offset += 8 + size

    def accessor(self, index):
        a = self.doc["accessors"][index]
        if "sparse" in a or "bufferView" not in a:
            fail("sparse or empty accessor %d where a plain one was expected" % index)
        view = self.doc["bufferViews"][a["bufferView"]]
        dtype = {5121: "<u1", 5123: "<u2", 5125: "<u4", 5126: "<f4"}[a["componentType"]]
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[a["type"]]
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        itemsize = np.dtype(dtype).itemsize
        stride = view.get("byteStride", itemsize * width)
        rows = [np.frombuffer(self.bin, dtype=dtype, count=width, offset=start + i * stride) for i in range(a["count"])] \
            if stride != itemsize * width else [np.frombuffer(self.bin, dtype=dtype, count=width * a["count"], offset=start)]
        values = np.concatenate(rows)
        return values.reshape(a["count"], width) if width > 1 else values


def main():
    glb_path, pc2_path, tolerance, frames_limit, per_frame, unclamp = parse_args()
    ref = read_pc2(pc2_path)
    glb = Glb(glb_path)
    animations = glb.doc.get("animations") or []
    times = glb.accessor(animations[0]["samplers"][0]["input"]).astype(np.float64) if animations else np.zeros(1)
    if len(times) != ref.shape[0]:
        fail("glTF has %d keyframes, PC2 %d" % (len(times), ref.shape[0]))
    primitive = glb.doc["meshes"][0]["primitives"][0]
    points = glb.doc["accessors"][primitive["attributes"]["POSITION"]]["count"]
    if points != ref.shape[1]:
        fail("glTF has %d vertices, PC2 %d" % (points, ref.shape[1]))
    used = np.unique(glb.accessor(primitive["indices"])) if "indices" in primitive else np.arange(points)

    # The file's rate as the scene's, so keyframes fall on whole frames.
    scene = bpy.context.scene
    if len(times) > 1 and times[1] > times[0]:
        scene.render.fps = max(1, int(round(1.0 / (times[1] - times[0]))))
        scene.render.fps_base = 1.0
    fps = scene.render.fps
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)
    result = bpy.ops.import_scene.gltf(filepath=glb_path)
    if "FINISHED" not in result:
        fail("the glTF importer failed on " + glb_path)
    meshes = [o for o in scene.objects if o.type == "MESH"]
    if len(meshes) != 1:
        fail("expected one mesh object, the import made %d" % len(meshes))
    obj = meshes[0]
    if len(obj.data.vertices) != len(used):
        fail("Blender's mesh has %d vertices, the primitive uses %d" % (len(obj.data.vertices), len(used)))

    diagonal = float(np.linalg.norm(ref.reshape(-1, 3).max(0) - ref.reshape(-1, 3).min(0))) or 1.0
    rest = np.empty(len(used) * 3)
    obj.data.vertices.foreach_get("co", rest)
    rest = rest.reshape(-1, 3)
    base = glb.accessor(primitive["attributes"]["POSITION"]).astype(np.float64)[used]
    off = np.abs(np.stack([rest[:, 0], rest[:, 2], -rest[:, 1]], axis=1) - base).max()
    if off > 1e-6 * diagonal:
        fail("Blender's rest vertices are not the primitive's in index order (%.2e of the diagonal off)" % (off / diagonal))

    keys = obj.data.shape_keys.key_blocks if obj.data.shape_keys else []
    if unclamp:
        # Diagnosis only: Blender's hard limits, past what the importer sets.
        for kb in keys:
            kb.slider_min, kb.slider_max = -10.0, 10.0

    depsgraph = bpy.context.evaluated_depsgraph_get()
    frames = len(times) if frames_limit is None else min(frames_limit, len(times))
    worst, worst_frame, worst_vertex, errors = 0.0, 0, 0, []
    co = np.empty(len(used) * 3)
    for f in range(frames):
        at = float(times[f]) * fps
        whole = int(np.floor(at + 1e-9))
        scene.frame_set(whole, subframe=max(0.0, at - whole))
        depsgraph = bpy.context.evaluated_depsgraph_get()
        evaluated = obj.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        if len(mesh.vertices) != len(used):
            fail("the evaluated mesh has %d vertices at frame %d" % (len(mesh.vertices), f))
        mesh.vertices.foreach_get("co", co)
        evaluated.to_mesh_clear()
        world = np.array(evaluated.matrix_world, dtype=np.float64)
        local = co.reshape(-1, 3)
        z_up = local @ world[:3, :3].T + world[:3, 3]
        y_up = np.stack([z_up[:, 0], z_up[:, 2], -z_up[:, 1]], axis=1)
        diff = np.abs(y_up - ref[f, used]).max(axis=1)
        k = int(diff.argmax())
        errors.append(float(diff[k]) / diagonal)
        if diff[k] > worst:
            worst, worst_frame, worst_vertex = float(diff[k]), f, int(used[k])
    relative = worst / diagonal
    if per_frame:
        for f, e in enumerate(errors):
            print("frame %d: %.3e" % (f, e))
    print("%s: Blender %s (glTF importer %s) over %d frames x %d vertices: max error %.2e of the bbox diagonal "
          "(frame %d, vertex %d); bar %g" % (
              glb_path, bpy.app.version_string, ".".join(map(str, addon_version())), frames, len(used),
              relative, worst_frame, worst_vertex, tolerance))
    sys.stdout.flush()
    sys.exit(0 if relative <= tolerance else 1)


def addon_version():
    import addon_utils
    for module in addon_utils.modules():
        if module.__name__ == "io_scene_gltf2":
            return module.bl_info.get("version", ())
    return ()


main()
