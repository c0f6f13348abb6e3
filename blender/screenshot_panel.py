"""The picture of the add-on's panel in docs/: Blender's window under a virtual display,
the Properties editor on its Output tab, the cube scene and camera of the factory startup.

    xvfb-run -a -s "-screen 0 1000x2000x24" blender --factory-startup --enable-event-simulate \\
        --window-geometry 0 0 1000 2000 --python blender/screenshot_panel.py -- ADDON_DIR OUT.png

The 3D view becomes a Properties editor tall enough to show the Output tab down to the
panel; the picture is that editor.
"""

import os
import sys

import bpy

ADDON_DIR, OUT = sys.argv[sys.argv.index("--") + 1 :][:2]
sys.path.insert(0, ADDON_DIR)
import linework_blender  # noqa: E402


linework_blender.register()


def big_area():
    """The default layout's largest area (the 3D view)."""
    return max(bpy.context.window.screen.areas, key=lambda a: a.width * a.height)


def step(work, then=None, after=1.0):
    """Runs ``work`` in a timer; Blender quits if it fails, else ``then`` follows."""

    def run():
        try:
            work()
        except Exception:
            import traceback

            traceback.print_exc()
            bpy.ops.wm.quit_blender()
            return None
        if then is not None:
            bpy.app.timers.register(then, first_interval=after)
        return None

    return run


def to_properties():
    window = bpy.context.window
    window.event_simulate(type="ESC", value="PRESS")  # closes the splash screen
    window.event_simulate(type="ESC", value="RELEASE")
    big_area().type = "PROPERTIES"


def to_output_tab():
    big_area().spaces.active.context = "OUTPUT"


def shoot():
    with bpy.context.temp_override(window=bpy.context.window, area=big_area()):
        bpy.ops.screen.screenshot_area(filepath=os.path.abspath(OUT))
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(step(to_properties, step(to_output_tab, step(shoot))), first_interval=1.0)
