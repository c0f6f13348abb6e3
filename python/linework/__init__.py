"""Exact vector line drawings of triangle meshes.

Open a mesh once, draw it from any number of views (from any number of threads):

>>> import linework
>>> model = linework.Model.open("part.obj")
>>> drawing = model.draw(view="front", hidden="dashed")
>>> open("front.svg", "w").write(drawing.svg())
>>> [p.points.shape for p in drawing.polylines][:3]

Options have the CLI's names (``--crease-angle`` is ``crease_angle``) and defaults.
Failures raise :class:`LineworkError` with the CLI's one-line message.
"""

from __future__ import annotations

import json as _json
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import os

import numpy as np

# Mesa's Vulkan device-select layer complains about XDG_RUNTIME_DIR on headless machines;
# it only orders GPUs, which wgpu does itself (as the CLI does, before any GPU is opened).
os.environ.setdefault("NODEVICE_SELECT", "1")

from . import _linework  # noqa: E402
from ._linework import LineworkError  # noqa: E402

__all__ = ["Model", "Drawing", "Polyline", "LineworkError", "inspect", "__version__"]
__version__ = _linework.__version__

Vec3 = Tuple[float, float, float]


@dataclass(frozen=True)
class Polyline:
    """A chained line: its kind, whether it is seen, and its points.

    ``points`` is an ``(n, 2)`` float32 array of image points (the drawing's unit, y
    down); ``points3d`` an ``(n, 3)`` float64 array of the same vertices in the mesh
    file's coordinates. A closed polyline does not repeat its first point.
    """

    kind: str
    visible: bool
    closed: bool
    points: np.ndarray
    points3d: np.ndarray
    object: Optional[str] = None
    qi: Optional[int] = None
    """With ``hidden_levels``: a hidden polyline's level (front-facing surfaces in front)."""


class Drawing:
    """One view's lines: ``svg()``, ``json()``, ``pdf()``, ``polylines`` and ``stats``."""

    __slots__ = ("_native", "_polylines", "_stats")

    def __init__(self, native: Any) -> None:
        self._native = native
        self._polylines: Optional[List[Polyline]] = None
        self._stats: Optional[Dict[str, Any]] = None

    def svg(self) -> str:
        """The layered SVG document, as ``linework draw -o out.svg`` writes it."""
        return self._native.svg()

    def json(self) -> str:
        """The JSON document, as ``linework draw -o out.json`` writes it."""
        return self._native.json()

    def pdf(self) -> bytes:
        """The PDF document, as ``linework draw -o out.pdf`` writes it."""
        return self._native.pdf()

    @property
    def width(self) -> int:
        """Raster width in pixels."""
        return self._native.width

    @property
    def height(self) -> int:
        """Raster height in pixels."""
        return self._native.height

    @property
    def polylines(self) -> List[Polyline]:
        """The polylines: visible ones, and hidden ones when ``hidden`` kept them."""
        if self._polylines is None:
            self._polylines = [
                Polyline(
                    kind=kind,
                    visible=visible,
                    closed=closed,
                    points=np.frombuffer(xy, dtype="<f4").reshape(-1, 2),
                    points3d=np.frombuffer(xyz, dtype="<f8").reshape(-1, 3),
                    object=obj,
                    qi=qi,
                )
                for kind, visible, closed, xy, xyz, obj, qi in self._native.raw_polylines()
            ]
        return self._polylines

    @property
    def stats(self) -> Dict[str, Any]:
        """Counts (vertices, triangles, candidate edges, rays, …) and per-stage timings."""
        if self._stats is None:
            self._stats = _json.loads(self._native.stats_json())
        return self._stats

    def __repr__(self) -> str:
        return f"<linework.Drawing {self.width}x{self.height}, {len(self.polylines)} polylines>"


class Model:
    """A mesh prepared once — welded, its edge table and BVH built — drawn from any view.

    A ``Model`` may be drawn from several threads at once; the GIL is released while
    linework works.
    """

    __slots__ = ("_native",)

    def __init__(self, native: Any) -> None:
        self._native = native

    @staticmethod
    def open(
        path: Union[str, "os.PathLike[str]"],
        weld_tolerance: Optional[float] = None,
        weld: bool = True,
        allow_outside_refs: bool = False,
        max_triangles: Optional[int] = None,
        ldraw_library: Optional[Union[str, "os.PathLike[str]"]] = None,
        authored_lines: bool = False,
        ldraw_up: str = "y",
    ) -> "Model":
        """Loads and prepares an OBJ, STL, PLY, glTF or LDraw file.

        ``weld_tolerance``: vertices closer than this fraction of the bounding-box
        diagonal are merged (default 1e-5); ``weld=False`` shares only the vertices the
        file shares.

        The file is untrusted: the files it refers to (glTF buffers, OBJ ``mtllib``) are
        read only from its own folder, never through an absolute path, a ``file:`` URL,
        ``..`` or a symbolic link out of it; ``allow_outside_refs=True`` lifts that for
        files you trust. ``max_triangles``: a model of more triangles is refused (a
        :class:`LineworkError`) as soon as its header or first pass shows the count.
        ``ldraw_library``: an LDraw parts library (the folder with ``parts/`` and ``p/``)
        where an LDraw model's subfiles that it does not carry are looked for.
        ``authored_lines=True`` reads an LDraw model's hand-drawn edge lines, for the
        ``authored`` kind of :meth:`draw`. ``ldraw_up``: ``"y"`` (+Y up, the default),
        ``"z"`` (+Z up) or ``"native"`` (LDraw's own axes, −Y up).
        """
        library = None if ldraw_library is None else str(ldraw_library)
        return Model(
            _linework.Model.open(
                str(path), weld_tolerance, weld, allow_outside_refs, max_triangles, library,
                authored_lines, ldraw_up,
            )
        )

    @staticmethod
    def from_arrays(
        positions: Any,
        triangles: Any,
        object_ids: Any = None,
        object_names: Optional[Sequence[str]] = None,
        material_ids: Any = None,
        material_names: Optional[Sequence[str]] = None,
        material_colors: Optional[Sequence[Optional[Sequence[float]]]] = None,
        weld_tolerance: Optional[float] = None,
        weld: bool = True,
    ) -> "Model":
        """Prepares a model from arrays, with no file: the model ``Model.open`` gives for
        a file of the same triangles (welded alike, drawn byte for byte alike).

        ``positions``: n×3 numbers (float32 or float64); ``triangles``: m×3 integer
        vertex indices. Optional, one per triangle: ``object_ids`` (into
        ``object_names``) and ``material_ids`` (into ``material_names`` and
        ``material_colors``, linear RGB in 0..1; −1 for none). A wrong shape or dtype, an
        index out of range or a coordinate that is not finite raises
        :class:`LineworkError` naming the array.
        """
        p = _rows(positions, "positions", "fiu")
        t = _rows(triangles, "triangles", "iu")
        objects = None if object_ids is None else _ids(object_ids, "object_ids", len(t))
        materials = None if material_ids is None else _ids(material_ids, "material_ids", len(t))
        colors = [None if c is None else _color(c, k) for k, c in enumerate(material_colors or [])]
        native = _linework.Model.from_arrays(
            np.ascontiguousarray(p, dtype="<f8").tobytes(),
            np.ascontiguousarray(t, dtype="<i8").tobytes(),
            None if objects is None else objects.tobytes(),
            [str(n) for n in (object_names or [])],
            None if materials is None else materials.tobytes(),
            [str(n) for n in (material_names or [])],
            colors,
            weld_tolerance,
            weld,
        )
        return Model(native)

    @property
    def path(self) -> str:
        """The file it was opened from (empty for :meth:`from_arrays`)."""
        return self._native.path

    @property
    def stats(self) -> Dict[str, Any]:
        """The mesh's counts and the preparation's timings."""
        return _json.loads(self._native.stats_json())

    @property
    def warnings(self) -> List[str]:
        """What loading found wrong but not fatal (a missing material library)."""
        return list(self._native.warnings)

    def draw(
        self,
        view: str = "iso",
        eye: Optional[Vec3] = None,
        target: Optional[Vec3] = None,
        up: Optional[Vec3] = None,
        perspective: bool = False,
        fov: float = 35.0,
        size: Optional[Tuple[float, float]] = None,
        margin: Optional[float] = None,
        orbit: float = 0.0,
        fit: str = "bounds",
        zoom: float = 1.0,
        pan: Tuple[float, float] = (0.0, 0.0),
        units: Optional[str] = None,
        scale: Optional[float] = None,
        paper: Optional[str] = None,
        crease_angle: float = 40.0,
        hidden: str = "hide",
        kinds: Optional[Sequence[str]] = None,
        border_by: str = "object",
        contours: str = "mesh",
        min_length: float = 0.0,
        group_by: str = "none",
        stroke_width: Optional[Dict[str, float]] = None,
        line_color: Optional[Union[str, Dict[str, str]]] = None,
        hidden_levels: int = 0,
        feature_size: Union[float, str, None] = None,
    ) -> Drawing:
        """Draws one view; every option is the CLI's ``draw`` flag of the same name.

        ``view``: iso, front, back, left, right, top or bottom (orthographic unless
        ``perspective``); ``eye``/``target``/``up`` override it. ``size`` is (width,
        height), default 1024 × 1024 px. ``hidden``: hide, dashed or show. ``kinds``: any
        of silhouette, crease, boundary, intersection, border, authored, suggestive
        (default all but border, authored and suggestive; authored needs
        ``Model.open(..., authored_lines=True)``).
        ``units`` (px, mm, in), ``scale`` (drawing units per model unit) and ``paper``
        (``"A4"``, ``"letter,landscape"``) draw at true size. ``stroke_width`` maps a kind
        (or ``hidden``) to a width; ``line_color`` is one ``#RRGGBB`` for every kind or a
        map from kind to colour. ``hidden_levels`` N (1 … 9) keeps the hidden lines behind
        1 … N front-facing surfaces, each polyline with its level as ``qi``, in layers
        ``hidden-1`` … ``hidden-N``. ``feature_size`` (model units, or ``"3px"``) draws
        the mesh smoothed at that scale, so scan noise below it draws no specks; the
        drawing's ``stats["feature_size"]`` says how far that moved it.
        """
        widths = list(stroke_width.items()) if stroke_width else None
        colors: Optional[List[Tuple[Optional[str], str]]]
        if line_color is None:
            colors = None
        elif isinstance(line_color, str):
            colors = [(None, line_color)]
        else:
            colors = list(line_color.items())
        native = self._native.draw(
            view, _vec(eye), _vec(target), _vec(up), perspective, fov,
            _pair(size), margin, orbit, fit, zoom, _pair(pan), units, scale, paper,
            crease_angle, hidden, list(kinds) if kinds is not None else None,
            border_by, contours, min_length, group_by, widths, colors, hidden_levels,
            None if feature_size is None else str(feature_size),
        )
        return Drawing(native)

    def render(self, view: str = "iso", **options: Any) -> bytes:
        """The drawing over the GPU tone fill, as PNG bytes (``linework render``).

        Takes ``draw``'s camera and line options and the tone options of the CLI:
        ``fill`` (gooch, diffuse, normals, depth, none), ``cool``, ``warm``, ``alpha``,
        ``beta``, ``base``, ``light`` (a direction, default the camera's right axis),
        ``shading`` (flat, smooth), ``colors`` (material, base), ``lines``, ``msaa`` (1
        or 4) and ``background`` (``#RRGGBB`` or None for transparent). ``scale`` (pixels
        per model unit) draws an orthographic view unfitted, the target at the centre, as
        ``draw``'s does. At a ``feature_size`` the fill shows the smoothed surface too.
        """
        if not _linework.has_gpu_feature():
            raise LineworkError("this linework was built without the gpu feature")
        for key in ("eye", "target", "up", "light"):
            if key in options:
                options[key] = _vec(options[key])
        for key in ("size", "pan"):
            if key in options:
                options[key] = _pair(options[key])
        if "kinds" in options and options["kinds"] is not None:
            options["kinds"] = list(options["kinds"])
        if options.get("feature_size") is not None:
            options["feature_size"] = str(options["feature_size"])
        if options.get("stroke_width"):
            options["stroke_width"] = list(options["stroke_width"].items())
        color = options.get("line_color")
        if isinstance(color, str):
            options["line_color"] = [(None, color)]
        elif color:
            options["line_color"] = list(color.items())
        return self._native.render(view, **options)

    def __repr__(self) -> str:
        s = self.stats
        return f"<linework.Model {self.path!r}: {s['triangles']} triangles>"


def inspect(
    path: Union[str, "os.PathLike[str]"],
    crease_angle: float = 40.0,
    weld_tolerance: Optional[float] = None,
    weld: bool = True,
    allow_outside_refs: bool = False,
    max_triangles: Optional[int] = None,
    ldraw_library: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Dict[str, Any]:
    """The inspect report (welding, topology, crease angles) as a dict, as
    ``linework inspect --json`` prints it (``allow_outside_refs``, ``max_triangles``
    and ``ldraw_library`` as for :meth:`Model.open`)."""
    library = None if ldraw_library is None else str(ldraw_library)
    return _json.loads(
        _linework.inspect_json(
            str(path), crease_angle, weld_tolerance, weld, allow_outside_refs, max_triangles,
            library,
        )
    )


def _rows(a: Any, name: str, kinds: str) -> "np.ndarray":
    """``a`` as an n×3 array whose dtype is of one of the numpy ``kinds``."""
    arr = np.asarray(a)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise LineworkError(f"{name}: shape {arr.shape}, not (n, 3)")
    if arr.dtype.kind not in kinds:
        wanted = "numbers" if "f" in kinds else "integers"
        raise LineworkError(f"{name}: dtype {arr.dtype}, not {wanted}")
    if arr.dtype.kind == "u" and arr.size and arr.max() > np.iinfo(np.int64).max:
        raise LineworkError(f"{name}: an index of {arr.max()} is out of range")
    return arr


def _ids(a: Any, name: str, triangles: int) -> "np.ndarray":
    """``a`` as one integer id per triangle, little-endian int64."""
    arr = np.asarray(a)
    if arr.ndim != 1 or len(arr) != triangles:
        raise LineworkError(f"{name}: shape {arr.shape}, not ({triangles},): one per triangle")
    if arr.dtype.kind not in "iu":
        raise LineworkError(f"{name}: dtype {arr.dtype}, not integers")
    return np.ascontiguousarray(arr, dtype="<i8")


def _color(c: Sequence[float], k: int) -> Tuple[float, float, float]:
    rgb = tuple(float(x) for x in c)
    if len(rgb) != 3:
        raise LineworkError(f"material_colors: row {k} has {len(rgb)} values, not 3")
    return rgb  # type: ignore[return-value]


def _vec(v: Optional[Sequence[float]]) -> Optional[Tuple[float, float, float]]:
    if v is None:
        return None
    x, y, z = (float(c) for c in v)
    return (x, y, z)


def _pair(v: Optional[Sequence[float]]) -> Optional[Tuple[float, float]]:
    if v is None:
        return None
    a, b = (float(c) for c in v)
    return (a, b)

