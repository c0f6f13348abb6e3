"""Type hints for linework (the package's Python layer over its native module)."""

import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Vec3 = Tuple[float, float, float]
PathLike = Union[str, os.PathLike[str]]
View = Literal["iso", "front", "back", "left", "right", "top", "bottom"]
Kind = Literal["silhouette", "crease", "boundary", "intersection", "border", "authored", "suggestive"]

class LineworkError(Exception):
    """A linework failure: a bad file, a bad option, no GPU (the CLI's one-line message)."""

class Polyline:
    kind: Kind
    visible: bool
    closed: bool
    points: npt.NDArray[np.float32]
    """(n, 2) image points in the drawing's unit, y down."""
    points3d: npt.NDArray[np.float64]
    """(n, 3) the same vertices in the mesh file's coordinates."""
    object: Optional[str]
    qi: Optional[int]
    """With ``hidden_levels``: a hidden polyline's level (front-facing surfaces in front)."""

class Drawing:
    def svg(self) -> str: ...
    def json(self) -> str: ...
    def pdf(self) -> bytes: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def polylines(self) -> List[Polyline]: ...
    @property
    def stats(self) -> Dict[str, Any]: ...

class Model:
    @staticmethod
    def open(
        path: PathLike,
        weld_tolerance: Optional[float] = None,
        weld: bool = True,
        allow_outside_refs: bool = False,
        max_triangles: Optional[int] = None,
        ldraw_library: Optional[PathLike] = None,
    ) -> Model: ...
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
    ) -> Model: ...
    @property
    def path(self) -> str: ...
    @property
    def stats(self) -> Dict[str, Any]: ...
    @property
    def warnings(self) -> List[str]: ...
    def draw(
        self,
        view: View = "iso",
        eye: Optional[Vec3] = None,
        target: Optional[Vec3] = None,
        up: Optional[Vec3] = None,
        perspective: bool = False,
        fov: float = 35.0,
        size: Optional[Tuple[float, float]] = None,
        margin: Optional[float] = None,
        orbit: float = 0.0,
        fit: Literal["bounds", "sphere"] = "bounds",
        zoom: float = 1.0,
        pan: Tuple[float, float] = (0.0, 0.0),
        units: Optional[Literal["px", "mm", "in"]] = None,
        scale: Optional[float] = None,
        paper: Optional[str] = None,
        crease_angle: float = 40.0,
        hidden: Literal["hide", "dashed", "show"] = "hide",
        kinds: Optional[Sequence[Kind]] = None,
        border_by: Literal["object", "material"] = "object",
        contours: Literal["mesh", "smooth"] = "mesh",
        min_length: float = 0.0,
        group_by: Literal["none", "object"] = "none",
        stroke_width: Optional[Dict[str, float]] = None,
        line_color: Optional[Union[str, Dict[str, str]]] = None,
        hidden_levels: int = 0,
        feature_size: Union[float, str, None] = None,
    ) -> Drawing: ...
    def render(
        self,
        view: View = "iso",
        *,
        eye: Optional[Vec3] = None,
        target: Optional[Vec3] = None,
        up: Optional[Vec3] = None,
        perspective: bool = False,
        fov: float = 35.0,
        size: Optional[Tuple[float, float]] = None,
        margin: Optional[float] = None,
        orbit: float = 0.0,
        fit: Literal["bounds", "sphere"] = "bounds",
        zoom: float = 1.0,
        pan: Tuple[float, float] = (0.0, 0.0),
        scale: Optional[float] = None,
        crease_angle: float = 40.0,
        hidden: Literal["hide", "dashed", "show"] = "hide",
        kinds: Optional[Sequence[Kind]] = None,
        border_by: Literal["object", "material"] = "object",
        contours: Literal["mesh", "smooth"] = "mesh",
        min_length: float = 0.0,
        stroke_width: Optional[Dict[str, float]] = None,
        line_color: Optional[Union[str, Dict[str, str]]] = None,
        fill: Literal["gooch", "diffuse", "normals", "depth", "none"] = "gooch",
        cool: str = "#000066",
        warm: str = "#666600",
        alpha: float = 0.2,
        beta: float = 0.6,
        base: str = "#ffffff",
        light: Optional[Vec3] = None,
        shading: Literal["flat", "smooth"] = "flat",
        colors: Literal["material", "base"] = "material",
        lines: bool = True,
        msaa: int = 4,
        background: Optional[str] = "#ffffff",
        hidden_levels: int = 0,
        feature_size: Union[float, str, None] = None,
    ) -> bytes: ...

def inspect(
    path: PathLike,
    crease_angle: float = 40.0,
    weld_tolerance: Optional[float] = None,
    weld: bool = True,
    allow_outside_refs: bool = False,
    max_triangles: Optional[int] = None,
    ldraw_library: Optional[PathLike] = None,
) -> Dict[str, Any]: ...
