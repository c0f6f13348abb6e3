"""linework beside Blender's Line Art, in one Blender process.

    blender -b --factory-startup --python blender/bench_lineart.py -- MESH.obj OUT_DIR [ADDON_DIR]

Imports the mesh, aims a perspective camera at it (1024 × 768, 40 mm lens, from the
front right above), and times, in this process:

- linework's export (``export_scene.linework``'s work: gather the evaluated scene, prepare
  the model, draw, write the SVG), at the first camera and after the camera turns 5°, 10°
  and 15° about the vertical axis through the model's middle (the scene's triangles are
  unchanged, so those exports reuse the prepared model);
- Line Art (a scene Line Art modifier on a Grease Pencil object, Blender's defaults: crease
  angle 140°, i.e. linework's 40°, occlusion level 0): its first evaluation, and its
  re-evaluation after each turn.

Writes ``OUT_DIR/linework.svg`` and ``OUT_DIR/lineart.svg`` (Line Art's strokes projected
through the camera, for a picture of both at the first camera) and ``OUT_DIR/times.json``,
and prints a table row. ``ADDON_DIR`` is the folder holding ``linework_blender`` (default:
this script's folder); ``linework`` must be importable (its ``vendor/`` or installed).
"""

import json
import math
import os
import sys
import time

import bpy
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Matrix, Vector

TURNS_DEG = (5.0, 10.0, 15.0)


def arguments():
    args = sys.argv[sys.argv.index("--") + 1 :]
    mesh, out = args[0], args[1]
    addon_dir = args[2] if len(args) > 2 else os.path.dirname(os.path.abspath(__file__))
    return mesh, out, addon_dir


def import_mesh(path: str) -> float:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    start = time.perf_counter()
    if hasattr(bpy.ops.wm, "obj_import"):
        bpy.ops.wm.obj_import(filepath=path)
    else:
        bpy.ops.import_scene.obj(filepath=path)
    return time.perf_counter() - start


def bounds():
    points = []
    for obj in bpy.context.scene.objects:
        if obj.type == "MESH":
            points += [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lo = Vector(tuple(min(p[i] for p in points) for i in range(3)))
    hi = Vector(tuple(max(p[i] for p in points) for i in range(3)))
    return (lo + hi) * 0.5, (hi - lo).length * 0.5


def add_camera(center: Vector, radius: float):
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = 1024, 768
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.lens = 40.0
    scene.collection.objects.link(cam)
    scene.camera = cam
    direction = Vector((0.9, -1.2, 0.8)).normalized()
    cam.location = center + direction * radius * 2.6
    cam.rotation_euler = (-direction).to_track_quat("-Z", "Y").to_euler()
    # Line Art clips at the camera's range (default 0.1–100 m); LDraw models are in LDU.
    cam.data.clip_start = radius * 0.01
    cam.data.clip_end = radius * 10.0
    return cam


def turn(cam, center: Vector, degrees: float):
    """Turns the camera about the vertical axis through ``center`` (the scene is
    re-evaluated by whatever reads it next: that is what gets timed)."""
    rotation = Matrix.Translation(center) @ Matrix.Rotation(math.radians(degrees), 4, "Z") @ Matrix.Translation(-center)
    cam.matrix_world = rotation @ cam.matrix_world


def add_lineart():
    gp = bpy.data.grease_pencils.new("lineart")
    obj = bpy.data.objects.new("lineart", gp)
    bpy.context.scene.collection.objects.link(obj)
    layer = gp.layers.new("lines")
    layer.frames.new(bpy.context.scene.frame_current)
    material = bpy.data.materials.new("lines")
    bpy.data.materials.create_gpencil_data(material)
    gp.materials.append(material)
    modifier = obj.grease_pencil_modifiers.new("lineart", "GP_LINEART")
    modifier.source_type = "SCENE"
    modifier.target_layer = layer.info
    modifier.target_material = material
    return obj


def timed_update() -> float:
    start = time.perf_counter()
    bpy.context.view_layer.update()
    bpy.context.evaluated_depsgraph_get().update()
    return time.perf_counter() - start


def lineart_svg(obj, path: str):
    """Line Art's strokes, projected through the scene camera, as an SVG of polylines."""
    scene = bpy.context.scene
    w, h = scene.render.resolution_x, scene.render.resolution_y
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    strokes = []
    for layer in evaluated.data.layers:
        for frame in layer.frames:
            for stroke in frame.strokes:
                pts = []
                for p in stroke.points:
                    co = world_to_camera_view(scene, scene.camera, evaluated.matrix_world @ p.co)
                    pts.append(f"{co.x * w:.2f},{(1 - co.y) * h:.2f}")
                strokes.append(" ".join(pts))
    with open(path, "w") as out:
        out.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">\n')
        out.write('<rect width="100%" height="100%" fill="white"/>\n')
        for s in strokes:
            out.write(f'<polyline points="{s}" fill="none" stroke="black" stroke-width="1"/>\n')
        out.write("</svg>\n")
    return len(strokes)


def main():
    mesh, out, addon_dir = arguments()
    os.makedirs(out, exist_ok=True)
    sys.path.insert(0, addon_dir)
    from linework_blender import export

    import_s = import_mesh(mesh)
    center, radius = bounds()
    cam = add_camera(center, radius)
    times = {"mesh": os.path.basename(mesh), "import_s": import_s}

    options = export.Options()
    exports = []
    for k, degrees in enumerate((0.0,) + TURNS_DEG):
        if degrees:
            turn(cam, center, degrees - ((0.0,) + TURNS_DEG)[k - 1])
        result = export.export_scene(bpy.context, os.path.join(out, f"linework-{k}.svg"), options)
        exports.append(result.seconds)
    turn(cam, center, -TURNS_DEG[-1])
    os.replace(os.path.join(out, "linework-0.svg"), os.path.join(out, "linework.svg"))

    lineart = add_lineart()
    first = timed_update()
    strokes = lineart_svg(lineart, os.path.join(out, "lineart.svg"))
    again = []
    for k, degrees in enumerate(TURNS_DEG):
        turn(cam, center, degrees - ((0.0,) + TURNS_DEG)[k])
        again.append(timed_update())

    times.update(
        triangles=result.triangles,
        linework_export_s=exports,
        lineart_first_s=first,
        lineart_again_s=again,
        lineart_strokes=strokes,
    )
    with open(os.path.join(out, "times.json"), "w") as f:
        json.dump(times, f, indent=1)
    span = lambda xs: f"{min(xs):.2f}–{max(xs):.2f}"  # noqa: E731
    print(
        f"| {times['mesh']} | {times['triangles']:,} | {exports[0]:.2f} s | {span(exports[1:])} s | "
        f"{first:.2f} s | {span(again)} s |"
    )


main()
