"""The export itself, without Blender's user interface: in, the evaluated scene, its
active camera and the export options; out, an SVG or PDF of the exact lines, or a PNG of
the lines over Gooch tone, at the render resolution, and a one-line summary with the
``linework draw`` flags of the same view.
"""

import math
import os
import struct
import tempfile
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from . import camera, scene

KINDS = ("silhouette", "crease", "boundary", "intersection", "border")
DEFAULT_KINDS = ("silhouette", "crease", "boundary", "intersection")
STROKE_WIDTHS = {
    "silhouette": 2.0,
    "crease": 1.0,
    "boundary": 1.5,
    "intersection": 1.25,
    "border": 0.75,
    "hidden": 0.75,
}


@dataclass
class Options:
    """What the panel offers; the defaults are ``linework draw``'s."""

    file_format: str = "SVG"  # SVG, PDF or PNG (lines over tone)
    crease_angle: float = 40.0  # degrees
    kinds: List[str] = field(default_factory=lambda: list(DEFAULT_KINDS))
    hidden: str = "hide"  # hide, dashed or show
    hidden_levels: int = 0  # N > 0: hidden lines behind 1 … N surfaces, a layer each
    contours: str = "mesh"  # mesh or smooth
    stroke_width: Dict[str, float] = field(default_factory=lambda: dict(STROKE_WIDTHS))
    group_by_object: bool = False
    selected_only: bool = False


@dataclass
class Result:
    """What one export drew, and how long it took."""

    path: str
    polylines: Optional[int]  # None for a PNG
    triangles: int
    objects: int
    seconds: float
    command: str
    """The ``linework draw`` (or ``render``) command line of the same view, for the
    scene's triangles saved as MESH."""


def linework_module():
    """The linework package: the copy bundled in ``vendor/`` (the add-on zip for Blender
    3.4+), else the one installed (Blender 4.2+ installs the extension's wheel)."""
    try:
        from .vendor import linework
    except ImportError:
        import linework
    return linework


def draw_arguments(options: Options) -> Dict[str, object]:
    """``Model.draw`` keyword arguments for the options (the view's come separately)."""
    return {
        "crease_angle": _f32(options.crease_angle),
        "kinds": list(options.kinds),
        "hidden": options.hidden,
        "hidden_levels": options.hidden_levels,
        "contours": options.contours,
        "stroke_width": {k: _f32(w) for k, w in options.stroke_width.items()},
        "group_by": "object" if options.group_by_object else "none",
    }


def _f32(x: float) -> float:
    """``x`` rounded to the single precision linework keeps angles and widths in, so that
    the printed flags read back as the same number."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def option_flags(options: Options) -> str:
    """``linework draw`` flags for the options, as ``draw_arguments`` gives them."""
    flags = [
        f"--crease-angle={camera.shortest(_f32(options.crease_angle))}",
        f"--kinds={','.join(options.kinds)}",
        f"--hidden={options.hidden}",
        f"--contours={options.contours}",
    ]
    flags += [f"--stroke-width={k}={camera.shortest(_f32(w))}" for k, w in options.stroke_width.items()]
    if options.hidden_levels:
        flags.append(f"--hidden-levels={options.hidden_levels}")
    if options.group_by_object:
        flags.append("--group-by=object")
    return " ".join(flags)


def scene_view(context, arrays: scene.SceneArrays) -> Dict[str, object]:
    """The view through the scene's active camera, or a ValueError saying why not."""
    cam = context.scene.camera
    if cam is None:
        raise ValueError("the scene has no active camera")
    return camera.view_arguments(cam, context.scene.render, arrays.center())


def export_scene(context, path: str, options: Options) -> Result:
    """Draws the scene through its active camera to ``path``. The file is written whole
    or not at all: a failure leaves an existing file as it was."""
    start = time.perf_counter()
    arrays = scene.gather(context.evaluated_depsgraph_get(), options.selected_only)
    if len(arrays.triangles) == 0:
        raise ValueError("nothing to draw: the scene has no visible mesh")
    view = scene_view(context, arrays)
    model = prepared_model(arrays)
    polylines = None
    if options.file_format == "PNG":
        view["size"] = tuple(int(math.ceil(s)) for s in view["size"])
        data = model.render(**view, **_render_arguments(options))
        command = "linework render MESH"
    else:
        drawing = model.draw(**view, **draw_arguments(options))
        data = drawing.pdf() if options.file_format == "PDF" else drawing.svg().encode()
        polylines = len(drawing.polylines)
        command = "linework draw MESH"
    write_whole(path, data)
    return Result(
        path=path,
        polylines=polylines,
        triangles=len(arrays.triangles),
        objects=len(arrays.object_names),
        seconds=time.perf_counter() - start,
        command=f"{command} {camera.cli_flags(view)} {option_flags(options)}",
    )


_last_model = None  # (the arrays it was prepared from, the model)


def prepared_model(arrays: scene.SceneArrays):
    """The linework model of these arrays: the last export's, where the scene's triangles
    are the same (a camera turn, a change of options), else prepared anew (welding, edge
    table and BVH: most of an export's time on a large scene)."""
    global _last_model
    if _last_model is not None and _last_model[0].same_as(arrays):
        return _last_model[1]
    _last_model = None  # the old model's memory goes before the new one's comes
    model = linework_module().Model.from_arrays(**arrays.model_arguments())
    _last_model = (arrays, model)
    return model


def forget_model(*_args) -> None:
    """Drops the kept model (a new file is loaded, the add-on is disabled)."""
    global _last_model
    _last_model = None


def _render_arguments(options: Options) -> Dict[str, object]:
    args = draw_arguments(options)
    del args["group_by"]
    return args


def write_whole(path: str, data: bytes) -> None:
    """Writes through a temporary file beside ``path``, renamed over it when complete;
    an error names ``path`` (not the temporary file) and leaves nothing behind. (So the
    folder must be writable, even to replace a file in it.)"""
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix=".linework-", dir=folder)
    except OSError as e:
        raise OSError(f"cannot write {path}: {e.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as out:
            out.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # as open() would create it, not mkstemp's 0600
        os.replace(tmp, path)
    except BaseException as e:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise OSError(f"cannot write {path}: {e.strerror}") from None
        raise
