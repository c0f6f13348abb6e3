"""The scene's camera as linework's view: in, a Blender camera object and the scene's
render settings; out, the keyword arguments of ``Model.draw`` (eye, target, up,
perspective and field of view or scale, size, pan) that put every point where Blender's
own render (and ``world_to_camera_view``) puts it, and the same view as ``linework draw``
flags.

Blender frames a view by its sensor fit, lens shift and pixel aspect; linework by a
vertical field of view (or a scale) about an image centre, and a pan. The drawing has
square units: with a pixel aspect other than 1:1 its longer pixel side is stretched, as
Blender displays such a render.
"""

import math
from dataclasses import dataclass
from typing import Dict, Sequence, Tuple

Vec3 = Tuple[float, float, float]


@dataclass(frozen=True)
class Frame:
    """The rendered frame in drawing units: its size and the length the sensor fits."""

    width: float
    height: float
    fitted: float
    """The side the sensor (or the orthographic scale) spans: width or height."""


def render_frame(render, sensor_fit: str) -> Frame:
    """The frame of a scene's render settings (resolution, percentage, pixel aspect) for a
    camera with this sensor fit (``AUTO``, ``HORIZONTAL`` or ``VERTICAL``)."""
    winx = render.resolution_x * render.resolution_percentage // 100
    winy = render.resolution_y * render.resolution_percentage // 100
    aspx, aspy = float(render.pixel_aspect_x), float(render.pixel_aspect_y)
    smaller = min(aspx, aspy)
    width, height = winx * aspx / smaller, winy * aspy / smaller
    if sensor_fit == "AUTO":
        vertical = aspx * winx < aspy * winy
    else:
        vertical = sensor_fit == "VERTICAL"
    return Frame(width, height, height if vertical else width)


def _unit(v: Sequence[float]) -> Vec3:
    n = math.sqrt(sum(c * c for c in v))
    return (v[0] / n, v[1] / n, v[2] / n)


def camera_axes(matrix_world) -> Tuple[Vec3, Vec3, Vec3]:
    """The eye, the unit view direction (the camera's −Z) and the unit up (its +Y) of a
    camera's world matrix, its scale ignored as Blender's render ignores it."""
    m = [[float(matrix_world[r][c]) for c in range(4)] for r in range(4)]
    eye = (m[0][3], m[1][3], m[2][3])
    forward = _unit((-m[0][2], -m[1][2], -m[2][2]))
    up = _unit((m[0][1], m[1][1], m[2][1]))
    return eye, forward, up


def view_arguments(camera_object, render, center: Vec3) -> Dict[str, object]:
    """``Model.draw`` keyword arguments for the view through ``camera_object`` at the
    scene's render settings. ``center`` (the scene's middle) places the target of an
    orthographic view on the camera's axis beside the model, where linework puts the eye
    in front of everything; it does not move the picture."""
    if camera_object.type != "CAMERA":
        raise ValueError(f"the scene's camera '{camera_object.name}' is a {camera_object.type.lower()}, not a camera")
    cam = camera_object.data
    if cam.type not in ("PERSP", "ORTHO"):
        raise ValueError(f"camera '{camera_object.name}' is {cam.type}: linework draws perspective and orthographic cameras")
    frame = render_frame(render, cam.sensor_fit)
    eye, forward, up = camera_axes(camera_object.matrix_world)
    depth = sum((center[i] - eye[i]) * forward[i] for i in range(3))
    if cam.type == "PERSP" or depth <= 0.0:
        depth = max(depth, 1.0)
    target = tuple(eye[i] + forward[i] * depth for i in range(3))
    view: Dict[str, object] = {
        "eye": eye,
        "target": target,
        "up": up,
        "size": (frame.width, frame.height),
        "pan": (-cam.shift_x * frame.fitted, cam.shift_y * frame.fitted),
    }
    if cam.type == "PERSP":
        sensor = cam.sensor_height if cam.sensor_fit == "VERTICAL" else cam.sensor_width
        focal_px = cam.lens / sensor * frame.fitted
        view["perspective"] = True
        view["fov"] = math.degrees(2.0 * math.atan(frame.height * 0.5 / focal_px))
    else:
        view["scale"] = frame.fitted / cam.ortho_scale
    return view


def shortest(x: float) -> str:
    """A float as the shortest text that reads back as the same float."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def cli_flags(view: Dict[str, object]) -> str:
    """``linework draw`` flags that give the same view as ``Model.draw(**view)``."""
    def vec(v) -> str:
        return ",".join(shortest(c) for c in v)

    w, h = view["size"]
    flags = [
        f"--eye={vec(view['eye'])}",
        f"--target={vec(view['target'])}",
        f"--up={vec(view['up'])}",
        f"--size={shortest(w)}x{shortest(h)}",
        f"--pan={vec(view['pan'])}",
    ]
    if view.get("perspective"):
        flags += ["--perspective", f"--fov={shortest(view['fov'])}"]
    else:
        flags.append(f"--scale={shortest(view['scale'])}")
    return " ".join(flags)
