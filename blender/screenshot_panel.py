"""The picture of the add-on's panel in docs/: Blender's window under a virtual display,
the Properties editor on its Output tab, the cube scene and camera of the factory startup.

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup \\
        --window-geometry 0 0 1600 1000 --python blender/screenshot_panel.py -- ADDON_DIR OUT.png
"""

import os
import sys

import bpy

ADDON_DIR, OUT = sys.argv[sys.argv.index("--") + 1 :][:2]
sys.path.insert(0, ADDON_DIR)
import linework_blender  # noqa: E402

linework_blender.register()


def properties_area():
    for area in bpy.context.window.screen.areas:
        if area.type == "PROPERTIES":
            return area
    raise RuntimeError("no Properties editor in the default layout")


def shoot():
    area = properties_area()
    with bpy.context.temp_override(window=bpy.context.window, area=area):
        bpy.ops.screen.screenshot_area(filepath=os.path.abspath(OUT))
    bpy.ops.wm.quit_blender()


def prepare():
    area = properties_area()
    area.spaces.active.context = "OUTPUT"
    # Wide enough to read: take the width of the outliner/properties column from the 3D view.
    bpy.app.timers.register(shoot, first_interval=2.0)


bpy.app.timers.register(prepare, first_interval=1.0)
