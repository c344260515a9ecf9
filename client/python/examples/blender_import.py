"""Load an mpm-service mesh sequence into Blender as animated objects (and optionally render).

    mpmctl --server HOST:PORT frames SESSION --out DIR --meshes      # manifest.json + OBJs
    blender -b --python-exit-code 1 --python blender_import.py -- DIR \
        [--render FRAME] [--output PNG] [--samples 16] [--resolution 640 480] [--save FILE.blend]

DIR is a folder `mpmctl frames` (or `mpmctl submit --out`) wrote: manifest.json and one
frame_XXXX_<object>.obj per object and per collider per frame. Each scene object and collider
becomes a collection holding one Blender object per exported frame, shown only from its frame
until the next exported one (keyframed hide_viewport / hide_render), with one material per
scene object (coloured by its material type: fluid blue, elastic red, snow white, sand tan,
plasticine terracotta, neo_hookean green; colliders grey). Blender frame numbers are the
simulation's frame indices; the scene's fps follows the manifest's frame_duration. The scene's
+y up becomes Blender's +z up, as Blender's own OBJ importer does ((x, y, z) -> (x, -z, y)).

--render FRAME renders that frame with Cycles on the CPU, denoising off, to --output (default
DIR/render_<FRAME>.png), with a camera and a sun light added to frame the meshes.
Needs only Blender's bundled Python and numpy; nothing from mpm_client. blender_render.py
(beside it) imports it as a module (import_sequence(folder, only=frames)) to render frames to
PNGs with a floor, the domain box, camera and lights.
"""

import argparse
import json
import math
import os
import sys

import bpy
import numpy as np
from mathutils import Vector

COLOURS = {"fluid": (0.10, 0.35, 0.90, 1.0), "elastic": (0.85, 0.20, 0.15, 1.0),
           "snow": (0.92, 0.94, 0.97, 1.0), "sand": (0.80, 0.66, 0.42, 1.0),
           "plasticine": (0.72, 0.36, 0.22, 1.0), "neo_hookean": (0.20, 0.70, 0.30, 1.0),
           "collider": (0.35, 0.35, 0.38, 1.0)}


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender -b --python blender_import.py --",
                                description="Import an mpm-service mesh sequence")
    p.add_argument("dir", help="folder with manifest.json and frame_XXXX_<object>.obj files")
    p.add_argument("--render", type=int, metavar="FRAME", help="render this frame (Cycles, CPU)")
    p.add_argument("--output", help="PNG path of the render (default DIR/render_<FRAME>.png)")
    p.add_argument("--samples", type=int, default=16, help="Cycles samples per pixel")
    p.add_argument("--resolution", type=int, nargs=2, default=(640, 480), metavar=("W", "H"))
    p.add_argument("--save", help="save the .blend file here")
    p.add_argument("--keep", action="store_true", help="keep the objects already in the scene")
    return p.parse_args(argv)


def read_obj(path):
    """Vertices (V, 3) float32, triangles (F, 3) int32 and per-corner normals (F * 3, 3) or None,
    from an OBJ's v / vn / f lines (polygons are split into fans)."""
    vs, ns, faces, corner_normals = [], [], [], []
    with open(path, "r", encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("v "):
                vs.append(line[2:])
            elif line.startswith("vn "):
                ns.append(line[3:])
            elif line.startswith("f "):
                corners = [c.split("/") for c in line.split()[1:]]
                for k in range(1, len(corners) - 1):
                    tri = (corners[0], corners[k], corners[k + 1])
                    faces.append([int(c[0]) for c in tri])
                    corner_normals.append([int(c[2]) if len(c) > 2 and c[2] else 0 for c in tri])
    v = np.array(" ".join(vs).split(), dtype=np.float32).reshape(-1, 3)
    n = np.array(" ".join(ns).split(), dtype=np.float32).reshape(-1, 3)
    fi = np.array(faces, dtype=np.int64).reshape(-1, 3)
    fi = np.where(fi < 0, fi + len(v), fi - 1)  # 1-based; negative: relative to the end
    cn = np.array(corner_normals, dtype=np.int64).reshape(-1, 3)
    normals = None
    if len(n) and len(cn) and (cn > 0).all():
        normals = n[(cn - 1).ravel()]
    return v, fi.astype(np.int32), normals


def to_blender(a):
    """Scene coordinates (+y up) to Blender's (+z up): (x, y, z) -> (x, -z, y)."""
    return np.stack([a[:, 0], -a[:, 2], a[:, 1]], axis=1) if len(a) else a


def build_mesh(name, v, f, normals):
    me = bpy.data.meshes.new(name)
    v = np.ascontiguousarray(to_blender(v), dtype=np.float32)
    me.vertices.add(len(v))
    me.vertices.foreach_set("co", v.ravel())
    me.loops.add(3 * len(f))
    me.loops.foreach_set("vertex_index", np.ascontiguousarray(f, dtype=np.int32).ravel())
    me.polygons.add(len(f))
    me.polygons.foreach_set("loop_start", np.arange(0, 3 * len(f), 3, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.full(len(f), 3, dtype=np.int32))
    me.polygons.foreach_set("use_smooth", np.ones(len(f), dtype=bool))
    me.update(calc_edges=True)
    if normals is not None and len(normals) == 3 * len(f) and hasattr(me, "normals_split_custom_set"):
        try:  # the surface's own normals (Blender 3.x needs auto smooth for custom normals)
            if hasattr(me, "use_auto_smooth"):
                me.use_auto_smooth = True
            me.normals_split_custom_set([tuple(x) for x in to_blender(normals)])
        except (RuntimeError, TypeError, ValueError):
            pass
    me.validate(clean_customdata=False)
    return me


def make_material(name, material_type):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes.get("Principled BSDF")
    colour = COLOURS.get(material_type, (0.6, 0.6, 0.6, 1.0))
    mat.diffuse_color = colour
    if bsdf is not None:
        bsdf.inputs["Base Color"].default_value = colour
        bsdf.inputs["Roughness"].default_value = 0.15 if material_type == "fluid" else 0.5
    return mat


def key_visibility(ob, first_visible, end_visible, scene_start):
    """Shown on frames [first_visible, end_visible), hidden elsewhere (constant keys)."""
    for prop in ("hide_viewport", "hide_render"):
        if first_visible > scene_start:
            setattr(ob, prop, True)
            ob.keyframe_insert(prop, frame=scene_start)
        setattr(ob, prop, False)
        ob.keyframe_insert(prop, frame=first_visible)
        if end_visible is not None:
            setattr(ob, prop, True)
            ob.keyframe_insert(prop, frame=end_visible)
    if ob.animation_data and ob.animation_data.action:
        for fc in ob.animation_data.action.fcurves:
            for kp in fc.keyframe_points:
                kp.interpolation = "CONSTANT"


def import_sequence(folder, only=None):
    """Import the folder's OBJ meshes; `only` (frame indices) restricts them to those frames,
    each then shown until the next imported one. Returns (manifest, meshes imported,
    objects and colliders, (lo, hi) bounds of the imported meshes in Blender coordinates)."""
    with open(os.path.join(folder, "manifest.json"), "r", encoding="utf-8") as f:
        manifest = json.load(f)
    scene = bpy.context.scene
    objects = manifest["objects"]
    frames = manifest["frames"]
    if not frames:
        raise SystemExit("blender_import: %s has no frames" % folder)
    indices = [fr["index"] for fr in frames]
    scene.frame_start, scene.frame_end = min(indices), max(indices)
    fps = 1.0 / manifest["frame_duration"] if manifest["frame_duration"] > 0 else 24
    scene.render.fps = max(1, int(round(fps)))
    scene.render.fps_base = scene.render.fps / fps

    materials, collections, per_object = {}, {}, {}
    # Colliders (manifest "colliders", files of kind "collider") come in as objects do, grey.
    shown = objects + [dict(c, material_type="collider") for c in manifest.get("colliders", [])]
    for obj in shown:
        materials[obj["name"]] = make_material(obj["name"], obj.get("material_type", ""))
        coll = bpy.data.collections.new(obj["name"])
        scene.collection.children.link(coll)
        collections[obj["name"]] = coll
        per_object[obj["name"]] = []
    for fr in frames:
        for file in fr["files"]:
            if (file["kind"] in ("mesh", "collider") and file["format"] == "obj"
                    and file["object"] in per_object and (only is None or fr["index"] in only)):
                per_object[file["object"]].append((fr["index"], file["path"]))

    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    count = 0
    for name, entries in per_object.items():
        entries.sort()
        for k, (index, rel) in enumerate(entries):
            v, f, normals = read_obj(os.path.join(folder, rel))
            me = build_mesh("%s_%04d" % (name, index), v, f, normals)
            me.materials.append(materials[name])
            ob = bpy.data.objects.new("%s_%04d" % (name, index), me)
            collections[name].objects.link(ob)
            end = entries[k + 1][0] if k + 1 < len(entries) else None
            key_visibility(ob, index, end, scene.frame_start)
            if len(v):
                b = to_blender(v)
                lo, hi = np.minimum(lo, b.min(axis=0)), np.maximum(hi, b.max(axis=0))
            count += 1
    if not np.all(np.isfinite(lo)):
        lo, hi = np.zeros(3), np.ones(3)
    return manifest, count, len(per_object), (lo, hi)


def add_camera_and_light(bounds):
    lo, hi = bounds
    centre = Vector(((lo + hi) / 2).tolist())
    size = float(max(np.max(hi - lo), 1e-3))
    scene = bpy.context.scene
    target = bpy.data.objects.new("mpm_target", None)
    target.location = centre
    scene.collection.objects.link(target)
    cam = bpy.data.objects.new("mpm_camera", bpy.data.cameras.new("mpm_camera"))
    cam.location = centre + Vector((0.9 * size, -2.2 * size, 1.1 * size))
    track = cam.constraints.new("TRACK_TO")
    track.target = target
    track.track_axis = "TRACK_NEGATIVE_Z"
    track.up_axis = "UP_Y"
    scene.collection.objects.link(cam)
    scene.camera = cam
    sun = bpy.data.objects.new("mpm_sun", bpy.data.lights.new("mpm_sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(40), math.radians(10), math.radians(30))
    scene.collection.objects.link(sun)
    if scene.world is None:
        scene.world = bpy.data.worlds.new("mpm_world")
    scene.world.color = (0.05, 0.05, 0.06)
    if scene.world.use_nodes and scene.world.node_tree.nodes.get("Background"):
        scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.05, 0.05, 0.06, 1)


def render(frame, output, samples, resolution):
    scene = bpy.context.scene
    scene.frame_set(frame)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    if hasattr(scene.cycles, "use_preview_denoising"):
        scene.cycles.use_preview_denoising = False
    for layer in scene.view_layers:
        if hasattr(layer, "cycles") and hasattr(layer.cycles, "denoising_store_passes"):
            layer.cycles.denoising_store_passes = False
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = os.path.abspath(output)
    bpy.ops.render.render(write_still=True)


def main():
    args = parse_args()
    if not args.keep:
        for ob in list(bpy.data.objects):
            bpy.data.objects.remove(ob, do_unlink=True)
    manifest, count, objects, bounds = import_sequence(args.dir)
    print("blender_import: %d meshes of %d objects, frames %d..%d of scene %r"
          % (count, objects, bpy.context.scene.frame_start, bpy.context.scene.frame_end,
             manifest.get("scene", "")))
    add_camera_and_light(bounds)
    if args.render is not None:
        output = args.output or os.path.join(args.dir, "render_%04d.png" % args.render)
        render(args.render, output, args.samples, args.resolution)
        print("blender_import: rendered frame %d to %s" % (args.render, output))
    if args.save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save))
        print("blender_import: saved %s" % args.save)


if __name__ == "__main__":
    main()
