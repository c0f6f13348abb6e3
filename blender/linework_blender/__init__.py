"""linework for Blender: exact vector line drawings of the scene as its active camera sees
it. In, the evaluated scene (modifiers applied, instances expanded) and the export
options; out, an SVG or PDF of the lines, or a PNG of the lines over Gooch tone, at the
render resolution.

This module is the user interface: the options as properties (on the scene for the
panel, on the operator for scripts and File > Export), the operator
``export_scene.linework`` and the panel in Properties > Output. ``scene`` reads the
geometry, ``camera`` the view, ``export`` draws and writes.
"""

bl_info = {
    "name": "linework: exact line drawings",
    "author": "the linework authors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Export > Line drawing (linework); Properties > Output",
    "description": "Exact vector line drawings (SVG, PDF) through the camera",
    "category": "Import-Export",
}

import math
import os
import traceback

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from . import export


FORMATS = [
    ("SVG", "SVG", "Layered SVG of the lines, in pixels of the render resolution"),
    ("PDF", "PDF", "PDF of the lines"),
    ("PNG", "PNG (lines over tone)", "The lines over Gooch tone, rendered on the GPU"),
]
HIDDEN = [
    ("hide", "Hide", "Leave hidden lines out"),
    ("dashed", "Dashed", "Draw hidden lines dashed"),
    ("show", "Show", "Draw hidden lines solid"),
]
CONTOURS = [
    ("mesh", "Mesh", "Silhouettes along mesh edges between front and back faces"),
    ("smooth", "Smooth", "Smooth contours, the zero set of interpolated vertex normals"),
]


def _width(kind: str) -> FloatProperty:
    return FloatProperty(
        name=f"{kind.capitalize()} width",
        description=f"Stroke width of {kind} lines in pixels",
        default=export.STROKE_WIDTHS[kind],
        min=0.01,
        soft_max=10.0,
    )


class LineworkOptions:
    """The export's options, shared by the scene's settings and the operator."""

    file_format: EnumProperty(name="Format", items=FORMATS, default="SVG")
    crease_angle: FloatProperty(
        name="Crease angle",
        description="Edges whose faces turn by more than this are creases",
        subtype="ANGLE",
        default=math.radians(40.0),
        min=0.0,
        max=math.pi,
    )
    silhouette: BoolProperty(name="Silhouettes", default=True)
    crease: BoolProperty(name="Creases", default=True)
    boundary: BoolProperty(name="Boundaries", default=True)
    intersection: BoolProperty(name="Intersections", default=True)
    border: BoolProperty(name="Borders", description="Where two objects meet", default=False)
    hidden: EnumProperty(name="Hidden lines", items=HIDDEN, default="hide")
    hidden_levels: IntProperty(
        name="Hidden levels",
        description="Hidden lines behind 1 … N front-facing surfaces, a layer each (0: as Hidden lines says)",
        default=0,
        min=0,
        max=9,
    )
    contours: EnumProperty(name="Contours", items=CONTOURS, default="mesh")
    silhouette_width: _width("silhouette")
    crease_width: _width("crease")
    boundary_width: _width("boundary")
    intersection_width: _width("intersection")
    border_width: _width("border")
    hidden_width: _width("hidden")
    group_by_object: BoolProperty(
        name="Group by object", description="One SVG group per object in each layer"
    )
    selected_only: BoolProperty(name="Selected only", description="Draw the selected objects only")

    def export_options(self) -> export.Options:
        return export.Options(
            file_format=self.file_format,
            crease_angle=round(math.degrees(self.crease_angle), 4),
            kinds=[k for k in export.KINDS if getattr(self, k)],
            hidden=self.hidden,
            hidden_levels=self.hidden_levels,
            contours=self.contours,
            stroke_width={k: getattr(self, f"{k}_width") for k in export.STROKE_WIDTHS},
            group_by_object=self.group_by_object,
            selected_only=self.selected_only,
        )


OPTION_NAMES = [name for name in LineworkOptions.__annotations__]


class LineworkSettings(LineworkOptions, bpy.types.PropertyGroup):
    """The panel's options, kept with the scene."""

    filepath: StringProperty(name="File", subtype="FILE_PATH", default="//drawing.svg")


class EXPORT_SCENE_OT_linework(LineworkOptions, bpy.types.Operator):
    """Draw the scene's exact lines as its active camera sees it (linework)"""

    bl_idname = "export_scene.linework"
    bl_label = "Export line drawing (linework)"
    bl_options = {"PRESET"}

    filepath: StringProperty(subtype="FILE_PATH")
    filter_glob: StringProperty(default="*.svg;*.pdf;*.png", options={"HIDDEN"})

    def invoke(self, context, event):
        if not self.filepath:
            stem = os.path.splitext(bpy.data.filepath or "untitled.blend")[0]
            self.filepath = stem + "." + self.file_format.lower()
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def check(self, context):
        """Keeps the file browser's extension that of the format (as ExportHelper does)."""
        fixed = bpy.path.ensure_ext(self.filepath, "." + self.file_format.lower())
        if fixed != self.filepath:
            self.filepath = fixed
            return True
        return False

    def execute(self, context):
        try:
            path = output_path(self.filepath, self.file_format)
            result = export.export_scene(context, path, self.export_options())
        except (ValueError, OSError, export.linework_module().LineworkError) as e:
            self.report({"ERROR"}, f"linework: {e}")
            return {"CANCELLED"}
        except Exception as e:  # a bug: the traceback to the console, one line to the user
            traceback.print_exc()
            self.report({"ERROR"}, f"linework: {type(e).__name__}: {e}")
            return {"CANCELLED"}
        lines = "" if result.polylines is None else f"{result.polylines} polylines, "
        self.report(
            {"INFO"},
            f"linework: {result.path}: {lines}{result.triangles} triangles in "
            f"{result.objects} objects, {result.seconds:.2f} s",
        )
        print(f"linework: the same view: {result.command}")
        return {"FINISHED"}


def output_path(filepath: str, file_format: str) -> str:
    """The absolute file to write, with the format's extension; a ValueError for no file
    name, or a path relative to an unsaved .blend file."""
    if filepath.startswith("//") and not bpy.data.filepath:
        raise ValueError(f"{filepath} is relative to the .blend file: save it first, or choose an absolute path")
    path = bpy.path.abspath(filepath)
    if not os.path.basename(path):
        raise ValueError(f"'{filepath}' names no file")
    extension = "." + file_format.lower()
    stem, ext = os.path.splitext(path)
    if ext.lower() in (".svg", ".pdf", ".png") and ext.lower() != extension:
        path = stem  # drawing.svg exported as PDF is drawing.pdf, not drawing.svg.pdf
    return bpy.path.ensure_ext(path, extension)


class RENDER_PT_linework(bpy.types.Panel):
    bl_label = "Export line drawing (linework)"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "output"

    def draw(self, context):
        settings = context.scene.linework
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(settings, "filepath")
        layout.prop(settings, "file_format")
        layout.prop(settings, "crease_angle")
        kinds = layout.column(heading="Lines", align=True)
        for kind in export.KINDS:
            kinds.prop(settings, kind)
        layout.prop(settings, "hidden")
        layout.prop(settings, "hidden_levels")
        layout.prop(settings, "contours")
        widths = layout.column(align=True)
        for kind in export.STROKE_WIDTHS:
            widths.prop(settings, f"{kind}_width")
        layout.prop(settings, "group_by_object")
        layout.prop(settings, "selected_only")
        row = layout.row()
        row.operator_context = "EXEC_DEFAULT"
        op = row.operator(EXPORT_SCENE_OT_linework.bl_idname, text="Export", icon="EXPORT")
        op.filepath = settings.filepath
        for name in OPTION_NAMES:
            setattr(op, name, getattr(settings, name))


@bpy.app.handlers.persistent
def _forget_model_on_load(*_args):
    export.forget_model()


def _menu_entry(self, context):
    self.layout.operator(EXPORT_SCENE_OT_linework.bl_idname, text="Line drawing (linework)")


CLASSES = (LineworkSettings, EXPORT_SCENE_OT_linework, RENDER_PT_linework)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.linework = PointerProperty(type=LineworkSettings)
    bpy.types.TOPBAR_MT_file_export.append(_menu_entry)
    bpy.app.handlers.load_pre.append(_forget_model_on_load)


def unregister():
    if _forget_model_on_load in bpy.app.handlers.load_pre:
        bpy.app.handlers.load_pre.remove(_forget_model_on_load)
    export.forget_model()
    bpy.types.TOPBAR_MT_file_export.remove(_menu_entry)
    del bpy.types.Scene.linework
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
