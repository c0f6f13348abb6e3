"""The vpype plugin, through vpype itself (``vpype_cli.execute``): a layer per kind named
as the SVG's, the points of ``Model.draw`` in CSS pixels scaled to the asked size, and a
pipeline that writes an SVG vpype reads back."""

import os

import numpy as np
import pytest

if os.environ.get("CI"):
    import vpype  # noqa: F401  (.ci/run installs it: a missing vpype fails there)
else:
    pytest.importorskip("vpype")

import vpype as vp  # noqa: E402
import vpype_cli  # noqa: E402

from linework import Model  # noqa: E402

MESH = "assets/bricks.obj"


def names(doc):
    return {lid: doc.layers[lid].property(vp.METADATA_FIELD_NAME) for lid in doc.layers}


def expected(hidden="hide", **draw):
    """Per layer name, the drawing's polylines as complex points (closed ones closed)."""
    d = Model.open(MESH).draw(hidden=hidden, **draw)
    out = {}
    for p in d.polylines:
        z = p.points[:, 0].astype(float) + 1j * p.points[:, 1].astype(float)
        if p.closed and len(z) > 2:
            z = np.append(z, z[0])
        out.setdefault(p.kind if p.visible else "hidden", []).append(z)
    return d, out


def test_a_layer_per_kind_with_the_drawings_points():
    doc = vpype_cli.execute(f"linework --view iso {MESH}")
    d, want = expected(view="iso")
    got = {names(doc)[lid]: list(doc.layers[lid]) for lid in doc.layers}
    assert set(got) == set(want) and "silhouette" in got and "crease" in got, set(got)
    for name, lines in want.items():
        assert len(got[name]) == len(lines), name
        for a, b in zip(got[name], lines):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-4)
    # One image pixel is one CSS pixel: the lines lie within the drawing's image.
    x0, y0, x1, y1 = doc.bounds()
    assert 0 <= x0 < x1 <= d.width and 0 <= y0 < y1 <= d.height


def test_width_scales_to_vpype_lengths_and_hidden_lines_get_their_layer():
    doc = vpype_cli.execute(f"linework --view front --hidden dashed --width 10cm {MESH}")
    d, want = expected(view="front", hidden="dashed")
    factor = vp.convert_length("10cm") / d.width
    got = {names(doc)[lid]: list(doc.layers[lid]) for lid in doc.layers}
    assert "hidden" in got and set(got) == set(want)
    for name, lines in want.items():
        for a, b in zip(got[name], lines):
            np.testing.assert_allclose(a, b * factor, rtol=0, atol=1e-3)
    x0, _, x1, _ = doc.bounds()
    assert x1 - x0 <= vp.convert_length("10cm") + 1e-6
    # The canvas is the page: 10 cm wide.
    assert doc.page_size[0] == pytest.approx(vp.convert_length("10cm"))


def test_the_first_kind_goes_to_the_layer_asked_for():
    doc = vpype_cli.execute(f"linework --layer 3 --kinds silhouette,crease {MESH}")
    assert names(doc)[3] == "silhouette"
    assert sorted(names(doc).values()) == ["crease", "silhouette"]


def test_a_pipeline_writes_an_svg_vpype_reads_back(tmp_path):
    out = tmp_path / "out.svg"
    vpype_cli.execute(f"linework --width 15cm {MESH} linemerge linesort write {out}")
    back = vpype_cli.execute(f"read {out}")
    assert len(back.layers) >= 2 and back.length() > 0
    original = vpype_cli.execute(f"linework --width 15cm {MESH}")
    # Merging and sorting keep the ink: the same total length, to write rounding.
    assert abs(back.length() - original.length()) <= 1e-3 * original.length()


def test_a_bad_mesh_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nf 1 2 3\n")
    with pytest.raises(Exception, match="bad.obj"):
        vpype_cli.execute(f"linework {bad}")


def test_scale_multiplies_and_cannot_come_with_a_width():
    one = vpype_cli.execute(f"linework {MESH}")
    half = vpype_cli.execute(f"linework --scale 0.5 {MESH}")
    np.testing.assert_allclose(np.array(half.bounds()), np.array(one.bounds()) * 0.5, atol=1e-3)
    with pytest.raises(Exception, match="--scale"):
        vpype_cli.execute(f"linework --scale 2 --width 10cm {MESH}")
