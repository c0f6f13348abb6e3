"""Model.from_arrays: the model Model.open gives for a file of the same triangles, and
malformed arrays refused with LineworkError naming the array."""

import json
import re

import numpy as np
import pytest

from linework import LineworkError, Model


def box(lo, hi):
    """An axis-aligned box: 8 corners and 12 triangles, counter-clockwise from outside."""
    p = np.array([[(hi if i & 1 else lo)[0], (hi if i & 2 else lo)[1], (hi if i & 4 else lo)[2]] for i in range(8)], float)
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    t = np.array([tri for a, b, c, d in quads for tri in ((a, b, c), (a, c, d))])
    return p, t


def two_boxes():
    """Two overlapping boxes as one soup, with one object id per box."""
    pa, ta = box((0, 0, 0), (2, 2, 2))
    pb, tb = box((1, 1, 1), (3, 2.5, 4))
    positions = np.vstack([pa, pb])
    triangles = np.vstack([ta, tb + len(pa)])
    objects = np.repeat([0, 1], [len(ta), len(tb)])
    return positions, triangles, objects


def write_obj(path, positions, triangles, objects, names):
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in positions]
    current = None
    for t, o in zip(triangles, objects):
        if o != current:
            lines.append(f"o {names[o]}")
            current = o
        lines.append("f " + " ".join(str(v + 1) for v in t))
    path.write_text("\n".join(lines) + "\n")


def without_title_and_timings(d):
    svg = re.sub(r"<title>.*</title>", "", d.svg())
    j = json.loads(d.json())
    j["stats"].pop("timings_ms")
    return svg, j


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_arrays_draw_as_the_file_of_their_triangles(tmp_path, dtype):
    positions, triangles, objects = two_boxes()
    names = ["a", "b"]
    obj = tmp_path / "boxes.obj"
    write_obj(obj, positions.astype(dtype), triangles, objects, names)
    from_file = Model.open(obj)
    from_arrays = Model.from_arrays(positions.astype(dtype), triangles.astype(np.int32), object_ids=objects, object_names=names)
    assert from_arrays.path == ""
    for view in ["iso", "top", "front"]:
        for hidden in ["hide", "dashed"]:
            a = from_file.draw(view=view, hidden=hidden)
            b = from_arrays.draw(view=view, hidden=hidden)
            assert a.polylines, view
            assert without_title_and_timings(a) == without_title_and_timings(b), (view, hidden)
    # Grouped by object, the names come through.
    svg = from_arrays.draw(group_by="object").svg()
    labels = set(re.findall(r'<g id="[a-z]+-part\d+" inkscape:label="([^"]+)">', svg))
    assert labels == {"a", "b"}, labels


@pytest.mark.parametrize(
    "spoil, message",
    [
        (lambda p, t: (p[:, :2], t), r"positions: shape \(16, 2\), not \(n, 3\)"),
        (lambda p, t: (p, t.astype(float)), "triangles: dtype float64, not integers"),
        (lambda p, t: (p.astype(str), t), "positions: dtype <U"),
        (lambda p, t: (np.where(np.arange(16)[:, None] == 5, np.nan, p), t), r"positions: row 5 is not finite"),
        (lambda p, t: (p, np.where(t == 3, 16, t)), r"triangles: row \d+ refers to vertex 16, of 16"),
        (lambda p, t: (p, -t), r"triangles: row \d+ refers to vertex -\d+, of 16"),
        (lambda p, t: (p, t[:, [0, 0, 1]]), r"triangles: none with a non-zero area"),
    ],
)
def test_malformed_arrays_are_a_clear_error(spoil, message):
    positions, triangles, _ = two_boxes()
    p, t = spoil(positions.copy(), triangles.copy())
    with pytest.raises(LineworkError, match=message):
        Model.from_arrays(p, t)


def test_bad_ids_are_a_clear_error():
    positions, triangles, objects = two_boxes()
    with pytest.raises(LineworkError, match=r"object_ids: shape \(23,\), not \(24,\)"):
        Model.from_arrays(positions, triangles, object_ids=objects[:-1])
    with pytest.raises(LineworkError, match="object_ids: row 0 is -1, not an id"):
        Model.from_arrays(positions, triangles, object_ids=objects - 1)
    with pytest.raises(LineworkError, match="material_ids: dtype float64, not integers"):
        Model.from_arrays(positions, triangles, material_ids=objects.astype(float))
    with pytest.raises(LineworkError, match="material_colors: row 0 has 2 values, not 3"):
        Model.from_arrays(positions, triangles, material_ids=objects, material_colors=[(1, 0)])


def test_materials_leave_the_lines_alone():
    """Material ids, names and colours are taken (they colour renders and the viewer)
    and change no line."""
    positions, triangles, objects = two_boxes()
    plain = Model.from_arrays(positions, triangles)
    coloured = Model.from_arrays(positions, triangles, material_ids=objects, material_names=["red", "blue"],
                                 material_colors=[(1, 0, 0), None])
    assert without_title_and_timings(plain.draw()) == without_title_and_timings(coloured.draw())
