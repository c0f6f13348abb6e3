"""The package against the CLI: the same JSON, SVG, PDF, PNG and inspect report for the
same mesh and flags; numpy arrays; errors; several threads on one Model."""

import json
import os
import struct
import threading

import numpy as np
import pytest

import linework

from conftest import SHARED

BRICKS = "assets/bricks.obj"
BRACKET = "assets/bracket.obj"
COLORS = "assets/cube-colors.obj"
CAR = str(SHARED / "ldraw-car.obj")
BUNNY = str(SHARED / "stanford-bunny.obj")

# (mesh, CLI flags, the same as keyword arguments)
CASES = [
    (BRICKS, [], {}),
    (BRICKS, ["--view", "front", "--hidden", "dashed"], {"view": "front", "hidden": "dashed"}),
    (
        BRACKET,
        ["--perspective", "--fov", "50", "--size", "640x480"],
        {"perspective": True, "fov": 50, "size": (640, 480)},
    ),
    (CAR, ["--units", "mm", "--scale", "0.4", "--view", "top"], {"units": "mm", "scale": 0.4, "view": "top"}),
    (
        CAR,
        ["--group-by", "object", "--kinds", "silhouette,border,crease", "--hidden", "show"],
        {"group_by": "object", "kinds": ["silhouette", "border", "crease"], "hidden": "show"},
    ),
    (
        BUNNY,
        ["--contours", "smooth", "--crease-angle", "60", "--min-length", "2"],
        {"contours": "smooth", "crease_angle": 60, "min_length": 2},
    ),
    (BRACKET, ["--paper", "A4,landscape", "--view", "right"], {"paper": "A4,landscape", "view": "right"}),
    (
        COLORS,
        ["--eye", "3,2,1", "--target", "0,0,0", "--up", "0,1,0", "--orbit", "30", "--zoom", "1.5",
         "--pan", "10,-5", "--margin", "8", "--border-by", "material", "--kinds", "border,silhouette"],
        {"eye": (3, 2, 1), "target": (0, 0, 0), "up": (0, 1, 0), "orbit": 30, "zoom": 1.5,
         "pan": (10, -5), "margin": 8, "border_by": "material", "kinds": ["border", "silhouette"]},
    ),
    (BRICKS, ["--fit", "sphere", "--view", "left"], {"fit": "sphere", "view": "left"}),
]


def without_timings(doc: str) -> dict:
    d = json.loads(doc)
    d["stats"].pop("timings_ms")
    return d


# The counts of a view's work: the CLI draws its one view alone, finding only the
# intersection lines that view may show, so it considers fewer candidates than a model
# drawn from any number of views (the same lines).
WORK = ("candidate_edges", "candidates_split", "rays", "proven_hidden", "entered_hidden",
        "shared_rays", "counted_pieces", "counts_checked", "rays_by")


def drawing_of(doc: str) -> dict:
    d = without_timings(doc)
    for k in WORK:
        d["stats"].pop(k)
    return d


@pytest.fixture(scope="module")
def models():
    cache = {}

    def get(path):
        if path not in cache:
            cache[path] = linework.Model.open(path)
        return cache[path]

    return get


@pytest.mark.parametrize("mesh,flags,kwargs", CASES)
def test_json_and_svg_equal_the_cli(cli, models, tmp_path, mesh, flags, kwargs):
    drawing = models(mesh).draw(**kwargs)
    out = cli("draw", mesh, "--format", "json", *flags).stdout.decode()
    assert drawing_of(drawing.json()) == drawing_of(out)
    svg = cli("draw", mesh, "--format", "svg", *flags).stdout.decode()
    assert drawing.svg() == svg


def test_styles_and_pdf_equal_the_cli(cli, models):
    flags = ["--hidden", "dashed", "--stroke-width", "crease=0.5", "--stroke-width", "hidden=1.5",
             "--line-color", "#112233", "--line-color", "silhouette=#00ff00"]
    d = models(BRICKS).draw(
        hidden="dashed",
        stroke_width={"crease": 0.5, "hidden": 1.5},
        line_color={None: "#112233", "silhouette": "#00ff00"},
    )
    assert d.svg() == cli("draw", BRICKS, *flags).stdout.decode()
    assert d.pdf() == cli("draw", BRICKS, "--format", "pdf", *flags).stdout
    one = models(BRICKS).draw(line_color="#112233")
    assert one.svg() == cli("draw", BRICKS, "--line-color", "#112233").stdout.decode()


def test_polylines_are_numpy_arrays_of_the_json_points(models):
    d = models(CAR).draw(hidden="dashed", group_by="object")
    doc = json.loads(d.json())
    assert len(d.polylines) == len(doc["polylines"]) > 100
    for p, q in zip(d.polylines, doc["polylines"]):
        assert p.points.dtype == np.float32 and p.points.ndim == 2 and p.points.shape[1] == 2
        assert p.points3d.dtype == np.float64 and p.points3d.shape == (len(p.points), 3)
        assert (p.kind, p.visible, p.closed, p.object) == (q["kind"], q["visible"], q["closed"], q["object"])
        np.testing.assert_array_equal(p.points, np.array(q["points"], dtype=np.float32))
        np.testing.assert_allclose(p.points3d, np.array(q["points3d"]), rtol=0, atol=1e-9)
    assert d.stats["rays"] == doc["stats"]["rays"] > 0
    assert (d.width, d.height) == (1024, 1024)
    assert models(CAR).stats["triangles"] == doc["stats"]["triangles"]


def test_inspect_equals_the_cli(cli):
    report = linework.inspect(CAR, crease_angle=30)
    assert report == json.loads(cli("inspect", CAR, "--json", "--crease-angle", "30").stdout)
    assert report["triangles"] > 20000


def test_render_equals_the_cli(cli, models, tmp_path):
    out = tmp_path / "c.png"
    r = cli("render", COLORS, "-o", out, "--size", "200x160", "--hidden", "dashed", "--msaa", "1", check=False)
    if r.returncode != 0 and not os.environ.get("CI"):
        pytest.skip("needs a GPU adapter (Debian: apt-get install mesa-vulkan-drivers libvulkan1)")
    assert r.returncode == 0, r.stderr.decode()
    png = models(COLORS).render(size=(200, 160), hidden="dashed", msaa=1)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    assert (width, height) == (200, 160)
    assert png == out.read_bytes()


def test_bad_files_and_options_raise_linework_error(tmp_path, models):
    with pytest.raises(linework.LineworkError, match="nope.obj: cannot read"):
        linework.Model.open("nope.obj")
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
    with pytest.raises(linework.LineworkError, match=r"bad.obj:3"):
        linework.Model.open(bad)
    m = models(BRICKS)
    for kwargs, says in [
        ({"view": "sideways"}, "not one of iso"),
        ({"hidden": "maybe"}, "not hide, dashed or show"),
        ({"kinds": ["wiggles"]}, "unknown kind `wiggles`"),
        ({"kinds": []}, "no kinds"),
        ({"size": (0, 10)}, "more than 0"),
        ({"crease_angle": 200}, "between 0 and 180"),
        ({"paper": "B7"}, "not a paper size"),
        ({"scale": 2, "perspective": True}, "orthographic"),
        ({"line_color": "red"}, "not a colour"),
        ({"fov": 200, "perspective": True}, "fov 200"),
    ]:
        with pytest.raises(linework.LineworkError, match=says):
            m.draw(**kwargs)
    assert issubclass(linework.LineworkError, Exception)
    with pytest.raises(linework.LineworkError, match="weld_tolerance"):
        linework.Model.open(BRICKS, weld_tolerance=-1)


def test_one_model_drawn_from_many_threads_at_once(models):
    m = models(CAR)
    views = ["iso", "front", "back", "left", "right", "top", "bottom", "iso"]
    want = {v: without_timings(m.draw(view=v, hidden="dashed").json()) for v in set(views)}
    got = {}
    errors = []
    barrier = threading.Barrier(len(views))

    def work(k, view):
        try:
            barrier.wait()
            got[k] = without_timings(m.draw(view=view, hidden="dashed").json())
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k, v)) for k, v in enumerate(views)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for k, v in enumerate(views):
        assert got[k] == want[v], v


def test_the_gil_is_released_while_drawing(models):
    # While one thread draws the bunny (tens of ms), another keeps running Python.
    m = models(BUNNY)
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(1)

    t = threading.Thread(target=tick)
    t.start()
    before = len(ticks)
    for _ in range(5):
        m.draw(view="front", contours="smooth")
    done.set()
    t.join()
    assert len(ticks) - before > 1000


def test_a_missing_material_library_is_a_warning(tmp_path):
    obj = tmp_path / "m.obj"
    obj.write_text("mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    m = linework.Model.open(obj)
    assert len(m.warnings) == 1 and "nowhere.mtl" in m.warnings[0]


def decode_png(data: bytes) -> np.ndarray:
    """An 8-bit RGB or RGBA PNG as an (h, w, channels) array (zlib and the five filters)."""
    import zlib

    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos : pos + 8])
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, color = header[:4]
    assert depth == 8 and color in (2, 6), header
    n = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    out = np.zeros((height, width * n), dtype=np.int32)
    stride = width * n + 1
    for y in range(height):
        kind, row = raw[y * stride], np.frombuffer(raw, np.uint8, width * n, y * stride + 1).astype(np.int32)
        up = out[y - 1] if y else np.zeros(width * n, np.int32)
        line = np.zeros(width * n, np.int32)
        for x in range(width * n):
            left = line[x - n] if x >= n else 0
            corner = up[x - n] if x >= n else 0
            if kind == 0:
                pred = 0
            elif kind == 1:
                pred = left
            elif kind == 2:
                pred = up[x]
            elif kind == 3:
                pred = (left + up[x]) // 2
            else:
                p = left + up[x] - corner
                pa, pb, pc = abs(p - left), abs(p - up[x]), abs(p - corner)
                pred = left if pa <= pb and pa <= pc else (up[x] if pb <= pc else corner)
            line[x] = (row[x] + pred) & 0xFF
        out[y] = line
    return out.reshape(height, width, n)


def test_render_at_a_scale_puts_the_lines_where_draw_does(models, cli):
    """``scale`` in render: the dark pixels span what draw's polylines span at that scale."""
    model = models(BRICKS)
    kwargs = {"view": "front", "scale": 1.0, "size": (160, 120), "pan": (7.0, -5.0)}
    try:
        png = model.render(**kwargs, fill="none", msaa=1)
    except linework.LineworkError:
        if os.environ.get("CI"):
            raise
        pytest.skip("needs a GPU adapter (Debian: apt-get install mesa-vulkan-drivers libvulkan1)")
    image = decode_png(png)
    ys, xs = np.nonzero(image[:, :, :3].max(axis=2) < 128)
    points = np.concatenate([p.points for p in model.draw(**kwargs).polylines])
    lo, hi = points.min(axis=0), points.max(axis=0)
    assert abs(xs.min() - lo[0]) <= 2 and abs(xs.max() - hi[0]) <= 2, (xs.min(), xs.max(), lo, hi)
    assert abs(ys.min() - lo[1]) <= 2 and abs(ys.max() - hi[1]) <= 2, (ys.min(), ys.max(), lo, hi)
    # At twice the scale the drawing is twice as wide: the scale is not refitted.
    wide = np.concatenate([p.points for p in model.draw(**{**kwargs, "scale": 2.0, "size": (320, 240)}).polylines])
    assert np.allclose(np.ptp(wide, axis=0), 2 * np.ptp(points, axis=0), atol=1e-3)


def test_hidden_levels_match_the_cli(cli, models, tmp_path):
    """``hidden_levels``: the CLI's JSON, each hidden polyline with its ``qi`` (1 … N)."""
    out = tmp_path / "levels.json"
    cli("draw", CAR, "-o", out, "--hidden-levels", "2")
    drawing = models(CAR).draw(hidden_levels=2)
    assert without_timings(drawing.json()) == without_timings(out.read_text())
    hidden = [p for p in drawing.polylines if not p.visible]
    assert hidden and {p.qi for p in hidden} == {1, 2}
    assert all(p.qi is None for p in drawing.polylines if p.visible)
    assert 'id="hidden-2"' in drawing.svg() and 'id="hidden-1"' in drawing.svg()
    with pytest.raises(linework.LineworkError, match="hidden_levels 10"):
        models(CAR).draw(hidden_levels=10)


def test_feature_size_matches_the_cli(cli, models, tmp_path):
    """``feature_size``: the CLI's ``--feature-size`` JSON, in pixels or model units, and
    suggestive contours among the kinds."""
    out = tmp_path / "smoothed.json"
    cli("draw", BUNNY, "-o", out, "--feature-size", "8px", "--contours", "smooth",
        "--kinds", "silhouette,crease,suggestive")
    drawing = models(BUNNY).draw(feature_size="8px", contours="smooth",
                                 kinds=["silhouette", "crease", "suggestive"])
    got, want = drawing_of(drawing.json()), drawing_of(out.read_text())
    for d in (got, want):
        d["stats"]["feature_size"].pop("build_ms")
    assert got == want
    stats = drawing.stats["feature_size"]
    assert stats["sigma"] > 0 and 0 < stats["moved_p95_px"] < stats["moved_max_px"] < 8
    assert any(p.kind == "suggestive" for p in drawing.polylines)
    units = models(BUNNY).draw(feature_size=stats["sigma"])
    assert units.stats["feature_size"]["sigma"] == pytest.approx(stats["sigma"])
    assert "feature_size" not in models(BUNNY).draw().stats
    with pytest.raises(linework.LineworkError, match="feature_size"):
        models(BUNNY).draw(feature_size="3 mm")


def test_render_draws_hidden_levels_dashed(models):
    """Hidden-line levels reach the GPU render as dashed lines (as in the SVG)."""
    model = models(BRICKS)
    try:
        plain = decode_png(model.render(size=(200, 160), fill="none", msaa=1))
    except linework.LineworkError:
        if os.environ.get("CI"):
            raise
        pytest.skip("needs a GPU adapter (Debian: apt-get install mesa-vulkan-drivers libvulkan1)")
    levels = decode_png(model.render(size=(200, 160), fill="none", msaa=1, hidden_levels=1))
    dark = lambda image: int((image[:, :, :3].max(axis=2) < 128).sum())  # noqa: E731
    assert dark(levels) > dark(plain) + 50, (dark(levels), dark(plain))


def test_ldraw_models_and_a_parts_library(cli, tmp_path):
    """An LDraw document draws as the CLI draws it; subfiles come from ``ldraw_library``."""
    car = SHARED.parent / "ldraw" / "car.mpd"
    out = tmp_path / "car.json"
    cli("draw", car, "-o", out)
    model = linework.Model.open(car)
    assert json.loads(model.draw().json())["polylines"] == json.loads(out.read_text())["polylines"]
    lib = tmp_path / "ldraw"
    (lib / "parts").mkdir(parents=True)
    (lib / "parts" / "tri.dat").write_text("3 16 0 0 0 10 0 0 0 0 10\n")
    doc = tmp_path / "m.ldr"
    doc.write_text("1 4 0 0 0 1 0 0 0 1 0 0 0 1 TRI.DAT\n")
    with pytest.raises(linework.LineworkError):
        linework.Model.open(doc)  # the part is nowhere: no triangles
    m = linework.Model.open(doc, ldraw_library=lib)
    assert m.stats["triangles"] == 1
    assert linework.inspect(doc, ldraw_library=lib)["objects"] == 1


def test_ldraw_authored_lines_and_axes():
    """``authored_lines=True`` reads the car's hand-drawn edges for the ``authored`` kind
    (without it there are none to draw); ``ldraw_up`` turns the model, and a bad value is
    a LineworkError."""
    car = SHARED.parent / "ldraw" / "car.mpd"
    authored = linework.Model.open(car, authored_lines=True).draw(kinds=["authored"])
    assert authored.polylines and all(p.kind == "authored" for p in authored.polylines)
    assert not linework.Model.open(car).draw(kinds=["authored"]).polylines
    native = linework.Model.open(car, ldraw_up="native").draw(view="front")
    turned = linework.Model.open(car).draw(view="front")
    assert native.json() != turned.json()
    with pytest.raises(linework.LineworkError, match="ldraw_up"):
        linework.Model.open(car, ldraw_up="x")


def test_render_fills_the_smoothed_surface_at_a_feature_size(models):
    """``render(feature_size=…)``: the fill is the smoothed surface, so its outline moves
    with the lines drawn from it."""
    model = models(BUNNY)
    options = dict(size=(256, 256), msaa=1, lines=False, background=None)
    try:
        plain = decode_png(model.render(**options))
    except linework.LineworkError:
        if os.environ.get("CI"):
            raise
        pytest.skip("needs a GPU adapter (Debian: apt-get install mesa-vulkan-drivers libvulkan1)")
    smoothed = decode_png(model.render(feature_size="16px", **options))
    inside = lambda image: image[:, :, 3] > 127  # noqa: E731
    assert (inside(plain) != inside(smoothed)).sum() > 20
