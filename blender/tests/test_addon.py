"""The add-on's checks, run inside Blender (``python/tests/test_blender.py`` starts it):

    blender -b --factory-startup --python-exit-code 1 --python blender/tests/test_addon.py -- CONFIG.json

CONFIG names the add-on zip to install, the ``linework`` CLI, the car OBJ and a folder for
output. For each scene (a cube; a cylinder through a plate, with a modifier and a
collection instance; the car OBJ imported) and each camera (perspective with shift,
vertical sensor fit with a 2:1 pixel aspect, automatic fit on a portrait frame with a 1:1.5
pixel aspect at 50 %, orthographic with shift), it checks that

- ``export_scene.linework`` writes an SVG whose paths equal ``linework draw``'s of the same
  triangles (written as an OBJ) with the printed camera flags;
- every drawn vertex lies where Blender's ``world_to_camera_view`` puts its 3D point, and
  the drawing's extent is the extent of the projected vertices, within 0.5 px;
- a PDF (its page the drawing's size) and a PNG (lines over tone, the drawing's size)
  export too; a camera turn reuses the prepared model; objects hidden from the render are
  left out and ``selected_only`` keeps the selection;
- failed exports (no camera, a camera that is not one, no file name, a missing folder, a
  folder in the way, a path relative to an unsaved .blend) report one line and leave no
  file, not even a temporary one.
"""

import json
import math
import os
import re
import subprocess
import sys

import addon_utils
import bpy
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

TOLERANCE_PX = 0.5


def install(zip_path: str):
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    addon_utils.enable("linework_blender", default_set=True, handle_error=None)
    import linework_blender

    return linework_blender


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("linework_blender", default_set=True, handle_error=None)  # reset above
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = 640, 480
    scene.render.resolution_percentage = 100
    return scene


def cube_scene(car):
    scene = empty_scene()
    bpy.ops.mesh.primitive_cube_add(size=2.0, location=(0.0, 0.0, 0.0), rotation=(0.3, 0.2, 0.5))
    return scene


def cylinder_scene(car):
    """A cylinder through a plate (an intersection), bevelled by a modifier, and the pair
    instanced a second time through a collection instance."""
    scene = empty_scene()
    parts = bpy.data.collections.new("parts")
    scene.collection.children.link(parts)
    bpy.ops.mesh.primitive_cylinder_add(vertices=24, radius=0.4, depth=3.0)
    cylinder = bpy.context.object
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    plate = bpy.context.object
    plate.scale = (3.0, 2.0, 0.2)
    bevel = plate.modifiers.new("bevel", "BEVEL")
    bevel.width = 0.05
    for obj in (cylinder, plate):
        for c in obj.users_collection:
            c.objects.unlink(obj)
        parts.objects.link(obj)
    bpy.ops.object.collection_instance_add(collection=parts.name, location=(4.0, 0.5, 0.0))
    return scene


def car_scene(car):
    scene = empty_scene()
    if hasattr(bpy.ops.wm, "obj_import"):
        bpy.ops.wm.obj_import(filepath=car)
    else:
        bpy.ops.import_scene.obj(filepath=car)
    return scene


def add_camera(scene, kind: str):
    """One of the three cameras, aimed at the scene's middle from a fixed direction."""
    data = bpy.data.cameras.new(kind)
    cam = bpy.data.objects.new(kind, data)
    scene.collection.objects.link(cam)
    scene.camera = cam
    lo, hi = scene_bounds(scene)
    center = (lo + hi) * 0.5
    radius = (hi - lo).length * 0.5
    direction = Vector((0.8, -1.3, 0.9)).normalized()
    cam.location = center + direction * radius * 3.2
    cam.rotation_euler = (-direction).to_track_quat("-Z", "Y").to_euler()
    if kind == "perspective":
        data.lens = 42.0
        data.shift_x, data.shift_y = 0.05, -0.03
    elif kind == "vertical-fit":
        data.sensor_fit = "VERTICAL"
        data.sensor_height = 20.0
        data.lens = 35.0
        scene.render.pixel_aspect_x = 2.0
        scene.render.resolution_x, scene.render.resolution_y = 300, 500
    elif kind == "portrait":
        data.lens = 30.0
        data.shift_x, data.shift_y = -0.02, 0.04
        scene.render.pixel_aspect_y = 1.5
        scene.render.resolution_x, scene.render.resolution_y = 400, 600
        scene.render.resolution_percentage = 50
    else:
        data.type = "ORTHO"
        data.ortho_scale = radius * 2.6
        data.shift_x, data.shift_y = -0.04, 0.06
    bpy.context.view_layer.update()
    return cam


def scene_bounds(scene):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    points = []
    for inst in depsgraph.object_instances:
        if inst.object.type == "MESH":
            m = inst.matrix_world
            points += [m @ v.co for v in inst.object.data.vertices]
    lo = Vector(tuple(min(p[i] for p in points) for i in range(3)))
    hi = Vector(tuple(max(p[i] for p in points) for i in range(3)))
    return lo, hi


def svg_paths(text: str):
    return re.findall(r'<path[^>]* d="([^"]*)"', text)


def pixel(scene, cam, point, size):
    co = world_to_camera_view(scene, cam, Vector(point))
    return (co.x * size[0], (1.0 - co.y) * size[1])


def check_same_as_cli(addon, config, name, scene):
    """The operator's SVG equals the CLI's on the same triangles and flags."""
    out = os.path.join(config["out"], name)
    svg = out + ".svg"
    levels = 1 if name.endswith("orthographic") else 0  # hidden-line levels, once a scene
    assert bpy.ops.export_scene.linework(filepath=svg, border=True, hidden_levels=levels) == {"FINISHED"}
    options = addon.export.Options(kinds=list(addon.export.KINDS), hidden_levels=levels)
    arrays = addon.scene.gather(bpy.context.evaluated_depsgraph_get())
    view = addon.export.scene_view(bpy.context, arrays)
    arrays.write_obj(out + ".obj")
    flags = addon.camera.cli_flags(view) + " " + addon.export.option_flags(options)
    cli_svg = out + "-cli.svg"
    run = subprocess.run(
        [config["cli"], "draw", out + ".obj", "-o", cli_svg, *flags.split()], capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    ours, theirs = svg_paths(open(svg).read()), svg_paths(open(cli_svg).read())
    assert ours, f"{name}: the export drew nothing"
    assert ours == theirs, f"{name}: {len(ours)} paths from Blender, {len(theirs)} from the CLI, not the same"
    return arrays, view, len(ours)


def check_projection(addon, name, scene, arrays, view):
    """Drawn points sit where Blender projects them; the drawing spans the projected vertices."""
    linework = addon.export.linework_module()
    cam = scene.camera
    size = view["size"]
    model = linework.Model.from_arrays(**arrays.model_arguments())
    drawing = model.draw(**view, kinds=["silhouette", "crease", "boundary"])
    worst = 0.0
    drawn = []
    for line in drawing.polylines:
        for p2, p3 in zip(line.points.tolist(), line.points3d.tolist()):
            q = pixel(scene, cam, p3, size)
            worst = max(worst, math.hypot(q[0] - p2[0], q[1] - p2[1]))
            drawn.append(p2)
    assert worst <= TOLERANCE_PX, f"{name}: a drawn point is {worst:.3f} px from Blender's projection"
    projected = [pixel(scene, cam, p, size) for p in arrays.positions.tolist()]
    for axis in (0, 1):
        for pick in (min, max):
            a, b = pick(p[axis] for p in drawn), pick(p[axis] for p in projected)
            assert abs(a - b) <= TOLERANCE_PX, f"{name}: the drawing ends at {a:.2f}, the vertices at {b:.2f}"
    return worst


def check_other_formats(config, name, view):
    out = os.path.join(config["out"], name)
    assert bpy.ops.export_scene.linework(filepath=out + ".pdf", file_format="PDF") == {"FINISHED"}
    pdf = open(out + ".pdf", "rb").read()
    box = [float(x) for x in re.search(rb"/MediaBox \[([^\]]*)\]", pdf).group(1).split()]
    want = [0.0, 0.0, view["size"][0] * 0.75, view["size"][1] * 0.75]  # 1 px = 0.75 pt
    assert all(abs(a - b) < 0.01 for a, b in zip(box, want)), f"{name}: PDF page {box}, not {want}"
    assert bpy.ops.export_scene.linework(filepath=out + ".png", file_format="PNG") == {"FINISHED"}
    image = bpy.data.images.load(out + ".png")
    w, h = (math.ceil(s) for s in view["size"])
    assert tuple(image.size) == (w, h), f"{name}: PNG is {tuple(image.size)}, the drawing {w}x{h}"


def check_model_reuse(addon, scene):
    """A camera turn reuses the prepared model; moving an object prepares it anew."""
    depsgraph = bpy.context.evaluated_depsgraph_get
    first = addon.export.prepared_model(addon.scene.gather(depsgraph()))
    scene.camera.rotation_euler.z += 0.2
    assert addon.export.prepared_model(addon.scene.gather(depsgraph())) is first
    next(o for o in scene.objects if o.type == "MESH").location.x += 0.5
    bpy.context.view_layer.update()
    assert addon.export.prepared_model(addon.scene.gather(depsgraph())) is not first


def check_file_mode(path):
    umask = os.umask(0)
    os.umask(umask)
    mode = os.stat(path).st_mode & 0o777
    assert mode == 0o666 & ~umask, f"{path}: mode {mode:o}, not as open() makes files"


def refused(says: str, **kwargs):
    """The export fails with an error report saying ``says``."""
    try:
        bpy.ops.export_scene.linework(**kwargs)
    except RuntimeError as e:  # the operator's error report
        assert says in str(e), e
    else:
        raise AssertionError(f"an export with {kwargs} succeeded")


def check_failures_leave_no_file(config):
    """Bad exports give a one-line error and leave no file, nor a temporary one."""
    out = config["out"]
    before = set(os.listdir(out))
    os.mkdir(os.path.join(out, "a-folder.svg"))
    refused("cannot write", filepath=os.path.join(out, "a-folder.svg"))
    refused("cannot write", filepath=os.path.join(out, "missing", "x.svg"))
    refused("names no file", filepath=out + os.sep)
    refused("save it first", filepath="//drawing.svg")
    cam = bpy.context.scene.camera
    bpy.context.scene.camera = bpy.data.objects.new("empty", None)
    refused("not a camera", filepath=os.path.join(out, "empty.svg"))
    bpy.context.scene.camera = None
    refused("no active camera", filepath=os.path.join(out, "no-camera.svg"))
    bpy.context.scene.camera = cam
    assert set(os.listdir(out)) == before | {"a-folder.svg"}, set(os.listdir(out)) - before


def check_what_is_drawn(addon, scene):
    """Objects hidden from the render are left out; ``selected_only`` keeps the selection."""
    gather = lambda selected=False: addon.scene.gather(bpy.context.evaluated_depsgraph_get(), selected)  # noqa: E731
    plate = next(o for o in scene.objects if o.name.startswith("Cube"))
    everything = gather().object_names
    plate.hide_render = True
    assert len(gather().object_names) == len(everything) - 2, gather().object_names  # it and its instance
    plate.hide_render = False
    for o in scene.objects:
        o.select_set(o.type == "MESH" and o.name.startswith("Cylinder"))
    assert gather(selected=True).object_names == ["Cylinder"], gather(selected=True).object_names


def main():
    config = json.load(open(sys.argv[sys.argv.index("--") + 1]))
    addon = install(config["addon"])
    results = []
    for scene_name, build in (("cube", cube_scene), ("cylinder", cylinder_scene), ("car", car_scene)):
        for kind in ("perspective", "vertical-fit", "portrait", "orthographic"):
            scene = build(config["car"])
            add_camera(scene, kind)
            name = f"{scene_name}-{kind}"
            arrays, view, paths = check_same_as_cli(addon, config, name, scene)
            worst = check_projection(addon, name, scene, arrays, view)
            results.append(f"{name}: {paths} paths, {len(arrays.object_names)} objects, worst {worst:.4f} px")
            if scene_name == "cylinder":
                assert len(arrays.object_names) == 4, arrays.object_names
                check_other_formats(config, name, view)
                check_file_mode(os.path.join(config["out"], name + ".svg"))
                check_model_reuse(addon, scene)
                check_what_is_drawn(addon, scene)
    check_failures_leave_no_file(config)
    print("\n".join(results))
    print("blender add-on: all checks passed")


main()
