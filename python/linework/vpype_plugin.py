"""The vpype plugin: ``vpype linework [options] MESH`` draws a mesh's exact lines into
the pipeline, one layer per kind of line, in vpype's units (CSS pixels, y down). As with
every vpype command, the options come before the argument:
``vpype linework --view iso --width 15cm part.stl linesort write out.svg``.

In: a mesh file and the common options of ``linework draw``. Out: the document with a
layer per kind that has lines (``silhouette``, ``crease``, ``boundary``,
``intersection``, ``border``, and ``hidden`` for hidden lines), each named by its
``vp_name`` as the SVG layers are: the first into ``--layer`` (default: vpype's target
layer, else a new one), the others into new layers. ``--width``, ``--height`` or ``--scale`` size the
drawing (vpype lengths such as ``15cm`` or ``4in``); without them one image pixel is one
CSS pixel. The drawing's canvas becomes the page where the document has none yet. Installed with ``pip install ./python[vpype]``.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import click
import numpy as np
import vpype as vp
import vpype_cli

from . import LineworkError, Model

#: The kinds of line in the order their layers are made (after the SVG's, front first).
KINDS = ("silhouette", "crease", "boundary", "intersection", "border")


def layers_of(drawing: Any, factor: float) -> Dict[str, List[np.ndarray]]:
    """The drawing's polylines as complex points per layer name, scaled by ``factor``:
    visible lines under their kind, hidden ones under ``hidden``."""
    layers: Dict[str, List[np.ndarray]] = {}
    for p in drawing.polylines:
        pts = p.points.astype(np.float64) * factor
        line = pts[:, 0] + 1j * pts[:, 1]
        if p.closed and len(line) > 2:
            line = np.append(line, line[0])
        layers.setdefault(p.kind if p.visible else "hidden", []).append(line)
    return layers


def scale_factor(
    size: Tuple[float, float], width: Optional[float], height: Optional[float], scale: Optional[float]
) -> float:
    """CSS pixels per image pixel for the drawing of ``size`` image pixels: to fit
    ``width`` and/or ``height`` (CSS pixels), or ``scale`` itself."""
    if scale is not None and (width is not None or height is not None):
        raise click.BadParameter("give --scale or --width/--height, not both")
    if scale is not None:
        if not scale > 0:
            raise click.BadParameter(f"--scale {scale} must be positive")
        return scale
    factors = [t / s for t, s in ((width, size[0]), (height, size[1])) if t is not None]
    if any(not f > 0 for f in factors):
        raise click.BadParameter("--width and --height must be positive")
    return min(factors) if factors else 1.0


@click.command()
@click.argument("mesh", type=vpype_cli.PathType(exists=True, dir_okay=False))
@click.option("--view", default="iso", help="iso, front, back, left, right, top, bottom (default iso).")
@click.option("--eye", nargs=3, type=float, default=None, help="Eye point (model units).")
@click.option("--target", nargs=3, type=float, default=None, help="Point looked at.")
@click.option("--up", nargs=3, type=float, default=None, help="Up direction.")
@click.option("--perspective", is_flag=True, help="Perspective projection.")
@click.option("--fov", type=float, default=35.0, help="Perspective field of view (degrees).")
@click.option("--crease-angle", type=float, default=40.0, help="Crease angle (degrees, default 40).")
@click.option("--kinds", default=None,
              help="Kinds to draw, comma-separated (default: all but border).")
@click.option("--hidden", type=click.Choice(["hide", "dashed"]), default="hide",
              help="Hidden lines: left out, or kept in a 'hidden' layer.")
@click.option("--contours", type=click.Choice(["mesh", "smooth"]), default="mesh", help="Silhouettes.")
@click.option("-W", "--width", type=vpype_cli.LengthType(), default=None, help="Drawing width (e.g. 15cm).")
@click.option("-H", "--height", type=vpype_cli.LengthType(), default=None, help="Drawing height.")
@click.option("-s", "--scale", type=float, default=None, help="CSS pixels per image pixel.")
@click.option("-l", "--layer", type=vpype_cli.LayerType(accept_new=True), default=None,
              help="Layer of the first kind (the others follow in new layers).")
@vpype_cli.global_processor
def linework(document: vp.Document, mesh: str, view: str, eye, target, up, perspective: bool,
             fov: float, crease_angle: float, kinds: Optional[str], hidden: str, contours: str,
             width: Optional[float], height: Optional[float], scale: Optional[float],
             layer: Optional[int]) -> vp.Document:
    """Exact line drawing of MESH (OBJ, STL, PLY, glTF): a layer per kind of line."""
    try:
        model = Model.open(mesh)
        drawing = model.draw(
            view=view, eye=eye, target=target, up=up, perspective=perspective,
            fov=fov, crease_angle=crease_angle, hidden=hidden, contours=contours,
            kinds=None if kinds is None else [k.strip() for k in kinds.split(",") if k.strip()],
        )
    except LineworkError as e:
        raise click.ClickException(str(e)) from e
    factor = scale_factor((drawing.width, drawing.height), width, height, scale)
    layers = layers_of(drawing, factor)
    # The drawing's canvas is the page, unless the pipeline already set one.
    if document.page_size is None:
        document.page_size = (drawing.width * factor, drawing.height * factor)
    first: Optional[int] = vpype_cli.single_to_layer_id(layer, document)
    for name in (*KINDS, "hidden"):
        if name not in layers:
            continue
        lc = vp.LineCollection(layers[name])
        lc.set_property(vp.METADATA_FIELD_NAME, name)
        document.add(lc, first if first is not None else document.free_id(), with_metadata=True)
        first = None
    return document


linework.help_group = "Plugins"  # type: ignore[attr-defined]
