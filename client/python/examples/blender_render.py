"""Render frames of a finished mpm-service run with Blender, headless, to PNGs.

    mpmctl run scenes/default.json --out out/default                # manifest.json + OBJs
    blender -b --factory-startup --python-exit-code 1 --python blender_render.py -- \
        out/default 60 120 [--png-dir DIR] [--prefix render_] [--samples 64] \
        [--resolution 960 540] [--engine cycles|eevee] [--domain X Y Z] \
        [--view-height 0.45] [--save FILE.blend]
    scripts/render.sh out/default 60 120 --png-dir client/python/examples/renders --prefix default-frame-

DIR is a folder `mpmctl run --out` or `mpmctl frames --meshes` wrote (manifest.json and
frame_XXXX_<object>.obj, the default --format obj). Only the meshes of the given frames are
imported, with blender_import.py's import_sequence (the module beside this file: same axes,
the scene's +y up becomes Blender's +z up, (x, y, z) -> (x, -z, y)). Each frame goes to
PNG_DIR/<prefix><FRAME as 4 digits>.png (default DIR/render_0060.png).

The look: per object, by its manifest material_type, a clear bluish water glass (fluid; its
shadow is a light blue tint rather than caustics, so it stays free of caustic noise at low
samples), red (elastic), white rough (snow), blender_import's colours otherwise, grey
colliders; a grey floor at the box bottom (y = 0), the domain box [0, X] x [0, Y] x [0, Z]
(--domain, default the unit box; the manifest does not carry it) as thin dark edges, a sun
and a pale sky. The camera looks from the front (the scene's +z side), a little from the right
and above, and frames the box's floor up to --view-height of its height (default 0.45, the
same for every frame; 1 shows the whole box). Cycles runs on the CPU with denoising off
(Debian's Blender has no OpenImageDenoise) and adaptive sampling: about 30 s a 960x540 frame
at 64 samples on 2 cores. --engine eevee works headless too (surfaceless EGL, software OpenGL)
but is slower there (about a minute a frame) and shows the water grey. Needs only Blender's
bundled Python and numpy.
"""

import argparse
import math
import os
import sys
import time

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_import  # noqa: E402  (beside this file)


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender -b --factory-startup --python blender_render.py --",
                                description="Render frames of an mpm-service run to PNGs")
    p.add_argument("dir", help="folder with manifest.json and frame_XXXX_<object>.obj files")
    p.add_argument("frames", type=int, nargs="+", metavar="FRAME", help="frame indices to render")
    p.add_argument("--png-dir", help="folder of the PNGs (default DIR; created if missing)")
    p.add_argument("--prefix", default="render_",
                   help="PNG name before the 4-digit frame number (default render_)")
    p.add_argument("--samples", type=int, default=64, help="samples per pixel (default 64)")
    p.add_argument("--resolution", type=int, nargs=2, default=(960, 540), metavar=("W", "H"))
    p.add_argument("--engine", choices=("cycles", "eevee"), default="cycles")
    p.add_argument("--domain", type=float, nargs=3, default=(1.0, 1.0, 1.0),
                   metavar=("X", "Y", "Z"), help="the scene's domain extent (default 1 1 1)")
    p.add_argument("--view-height", type=float, default=0.45, metavar="FRACTION",
                   help="the camera frames the box's floor up to this fraction of its height "
                        "(default 0.45; 1: the whole box)")
    p.add_argument("--save", help="also save the .blend file here")
    return p.parse_args(argv)


def principled(mat):
    mat.use_nodes = True
    return mat.node_tree.nodes.get("Principled BSDF")


def set_input(node, name, value):
    if node is not None and name in node.inputs:
        node.inputs[name].default_value = value


def water_material(name):
    """Clear bluish glass; shadow rays see a blue-tinted transparent surface instead."""
    mat = bpy.data.materials.new(name)
    bsdf = principled(mat)
    tint = (0.75, 0.88, 1.0, 1.0)
    set_input(bsdf, "Base Color", tint)
    set_input(bsdf, "Transmission", 1.0)
    set_input(bsdf, "IOR", 1.33)
    set_input(bsdf, "Roughness", 0.02)
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    out = nodes.get("Material Output")
    if bsdf is not None and out is not None:
        path = nodes.new("ShaderNodeLightPath")
        clear = nodes.new("ShaderNodeBsdfTransparent")
        clear.inputs["Color"].default_value = (0.55, 0.72, 0.95, 1.0)
        mix = nodes.new("ShaderNodeMixShader")
        links.new(path.outputs["Is Shadow Ray"], mix.inputs["Fac"])
        links.new(bsdf.outputs["BSDF"], mix.inputs[1])
        links.new(clear.outputs["BSDF"], mix.inputs[2])
        links.new(mix.outputs["Shader"], out.inputs["Surface"])
    mat.diffuse_color = tint
    # Eevee: refraction of what is behind (needs scene.eevee.use_ssr_refraction).
    mat.use_screen_refraction = True
    mat.blend_method = "BLEND"
    mat.show_transparent_back = False
    return mat


def solid_material(name, colour, roughness, specular=0.5):
    mat = bpy.data.materials.new(name)
    bsdf = principled(mat)
    set_input(bsdf, "Base Color", colour)
    set_input(bsdf, "Roughness", roughness)
    set_input(bsdf, "Specular", specular)
    mat.diffuse_color = colour
    return mat


def object_material(name, material_type):
    if material_type == "fluid":
        return water_material(name)
    if material_type == "elastic":
        return solid_material(name, (0.80, 0.06, 0.05, 1.0), 0.35)
    if material_type == "snow":
        return solid_material(name, (0.93, 0.94, 0.96, 1.0), 0.9, specular=0.2)
    colour = blender_import.COLOURS.get(material_type, (0.6, 0.6, 0.6, 1.0))
    return solid_material(name, colour, 0.6 if material_type == "collider" else 0.5)


def restyle(manifest):
    """Replace blender_import's plain materials with the render's, per collection."""
    types = {o["name"]: o.get("material_type", "") for o in manifest["objects"]}
    types.update({c["name"]: "collider" for c in manifest.get("colliders", [])})
    for name, material_type in types.items():
        coll = bpy.data.collections.get(name)
        if coll is None:
            continue
        mat = object_material(name + "_render", material_type)
        for ob in coll.objects:
            if ob.type == "MESH":
                ob.data.materials.clear()
                ob.data.materials.append(mat)


def link(ob, collection=None):
    (collection or bpy.context.scene.collection).objects.link(ob)
    return ob


def add_stage(domain):
    """Floor at the box bottom, the box's edges, camera, sun and sky. Returns the camera and
    the box's corners."""
    dx, dy, dz = domain  # scene axes; in Blender: x in [0, dx], y in [-dz, 0], z in [0, dy]
    size = max(dx, dy, dz)
    centre = Vector((dx / 2, -dz / 2, 0.0))
    stage = bpy.data.collections.new("render_stage")
    bpy.context.scene.collection.children.link(stage)

    floor_me = bpy.data.meshes.new("floor")
    half = 4.0 * size
    floor_me.from_pydata([(centre.x + sx * half, centre.y + sy * half, 0.0)
                          for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))], [], [(0, 1, 2, 3)])
    floor_me.materials.append(solid_material("floor", (0.30, 0.30, 0.29, 1.0), 0.8, 0.3))
    link(bpy.data.objects.new("floor", floor_me), stage)

    cube = [(x, -z, y) for x in (0, dx) for y in (0, dy) for z in (0, dz)]  # index 4x + 2y + z
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    box_me = bpy.data.meshes.new("domain_box")
    box_me.from_pydata(cube, [], quads)
    box_me.materials.append(solid_material("domain_box", (0.08, 0.08, 0.09, 1.0), 0.5))
    box = link(bpy.data.objects.new("domain_box", box_me), stage)
    wire = box.modifiers.new("edges", "WIREFRAME")  # the box's edges as thin struts
    wire.thickness = 0.008 * size
    wire.use_relative_offset = False
    wire.use_even_offset = True

    cam_data = bpy.data.cameras.new("render_camera")
    cam_data.lens = 40
    cam = link(bpy.data.objects.new("render_camera", cam_data), stage)
    look = Vector((-0.35, 2.3, -1.1))  # from the front (scene +z), a little right, and above
    cam.rotation_euler = look.to_track_quat("-Z", "Y").to_euler()
    bpy.context.scene.camera = cam

    sun_data = bpy.data.lights.new("render_sun", "SUN")
    sun_data.energy = 3.0
    sun_data.angle = math.radians(6)
    sun = link(bpy.data.objects.new("render_sun", sun_data), stage)
    sun.rotation_euler = (math.radians(38), math.radians(0), math.radians(-35))

    scene = bpy.context.scene
    if scene.world is None:
        scene.world = bpy.data.worlds.new("render_world")
    world = scene.world
    world.use_nodes = True
    sky = (0.62, 0.70, 0.82, 1.0)
    world.color = sky[:3]
    bg = world.node_tree.nodes.get("Background")
    if bg is not None:
        bg.inputs["Color"].default_value = sky
        bg.inputs["Strength"].default_value = 0.5
    return cam, [Vector(c) for c in cube]


def fit_camera(cam, corners, margin=0.06):
    """Move the camera along its view axis until the box's corners fill the frame, less a
    margin (the render resolution must be set: it gives the aspect)."""
    bpy.context.view_layer.update()
    co, _ = cam.camera_fit_coords(bpy.context.evaluated_depsgraph_get(),
                                  [x for c in corners for x in c])
    centre = sum(corners, Vector()) / len(corners)
    forward = cam.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))
    cam.location = co - forward.normalized() * (2.5 * margin * (co - centre).length)


def setup_render(args):
    scene = bpy.context.scene
    if args.engine == "cycles":
        scene.render.engine = "CYCLES"
        c = scene.cycles
        c.device = "CPU"
        c.samples = args.samples
        c.use_adaptive_sampling = True
        c.adaptive_threshold = 0.03
        c.use_denoising = False
        if hasattr(c, "use_preview_denoising"):
            c.use_preview_denoising = False
        c.max_bounces, c.diffuse_bounces, c.glossy_bounces = 32, 2, 4
        c.transmission_bounces, c.transparent_max_bounces = 32, 8
        c.caustics_reflective = c.caustics_refractive = False
        c.blur_glossy = 1.0
        c.sample_clamp_indirect = 5.0
        for layer in scene.view_layers:
            if hasattr(layer, "cycles") and hasattr(layer.cycles, "denoising_store_passes"):
                layer.cycles.denoising_store_passes = False
    else:
        scene.render.engine = "BLENDER_EEVEE"
        e = scene.eevee
        e.taa_render_samples = args.samples
        e.use_ssr = e.use_ssr_refraction = True
        e.use_gtao = True
        e.use_soft_shadows = True
        e.shadow_cascade_size = "2048"
    scene.render.resolution_x, scene.render.resolution_y = args.resolution
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    img = scene.render.image_settings
    img.file_format, img.color_mode, img.color_depth, img.compression = "PNG", "RGB", "8", 100


def main():
    args = parse_args()
    for ob in list(bpy.data.objects):  # the factory scene's cube, camera and light
        bpy.data.objects.remove(ob, do_unlink=True)
    wanted = sorted(set(args.frames))
    manifest, count, objects, _ = blender_import.import_sequence(args.dir, only=set(wanted))
    have = {fr["index"] for fr in manifest["frames"]
            if any(f["kind"] == "mesh" and f["format"] == "obj" for f in fr["files"])}
    missing = [f for f in wanted if f not in have]
    if missing:
        raise SystemExit("blender_render: no OBJ meshes for frame(s) %s in %s (%s)"
                         % (", ".join(map(str, missing)), args.dir,
                            "OBJ mesh frames: %d..%d" % (min(have), max(have)) if have else
                            "it has none: mpmctl run/frames --format obj writes them"))
    print("blender_render: %d meshes of %d objects for frames %s of scene %r"
          % (count, objects, " ".join(map(str, wanted)), manifest.get("scene", "")))
    restyle(manifest)
    cam, corners = add_stage(args.domain)
    setup_render(args)
    top = max(0.05, min(1.0, args.view_height)) * args.domain[1]  # the same for every frame
    fit_camera(cam, [Vector((c.x, c.y, min(c.z, top))) for c in corners])
    png_dir = args.png_dir or args.dir
    os.makedirs(png_dir, exist_ok=True)
    scene = bpy.context.scene
    for frame in args.frames:
        scene.frame_set(frame)
        path = os.path.abspath(os.path.join(png_dir, "%s%04d.png" % (args.prefix, frame)))
        scene.render.filepath = path
        start = time.time()
        bpy.ops.render.render(write_still=True)
        print("blender_render: frame %d -> %s (%.1f s, %d bytes)"
              % (frame, path, time.time() - start, os.path.getsize(path)))
    if args.save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save))
        print("blender_render: saved %s" % args.save)


if __name__ == "__main__":
    main()
