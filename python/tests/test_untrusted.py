"""Files from strangers through Python: a model reads only the files beside it unless
`allow_outside_refs=True`, and `max_triangles` refuses a larger model; the catalogue
example records such refusals as the models' errors."""

import base64
import json
import os
import re
import subprocess
import sys

import pytest

import linework

from conftest import REPO

SEED = REPO / "fuzz" / "seeds" / "tetrahedron.gltf"


@pytest.fixture
def folder(tmp_path):
    """`models/` beside `outside/secret.bin` (the tetrahedron's buffer), with the same
    buffer as `models/tetra.bin` and `models/sub/tetra.bin`, and `models/link.bin` a
    symbolic link to the outside file. Returns a function writing `models/NAME` with its
    buffer at `uri`."""
    text = SEED.read_text()
    data_uri = re.search(r'"(data:[^"]*)"', text).group(1)
    b64 = data_uri.split(",", 1)[1]
    buffer = base64.b64decode(b64)
    models, outside = tmp_path / "models", tmp_path / "outside"
    (models / "sub").mkdir(parents=True)
    outside.mkdir()
    for f in [outside / "secret.bin", models / "tetra.bin", models / "sub" / "tetra.bin"]:
        f.write_bytes(buffer)
    (models / "link.bin").symlink_to(outside / "secret.bin")

    def model(name, uri):
        path = models / name
        path.write_text(text.replace(data_uri, uri))
        return path

    model.models, model.secret = models, outside / "secret.bin"
    return model


REFUSED = [
    ("absolute", None, "is an absolute path"),
    ("parent", "../outside/secret.bin", "climbs out"),
    ("passwd", "../../../../../../../../etc/passwd", "climbs out"),
    ("file-url", "file://{secret}", "is a file: URL"),
    ("http", "http://example.com/secret.bin", "is a URL"),
    ("link", "link.bin", "symbolic link"),
]


@pytest.mark.parametrize("name,uri,says", REFUSED, ids=[r[0] for r in REFUSED])
def test_outside_buffers_are_refused_unless_trusted(folder, name, uri, says):
    uri = str(folder.secret) if uri is None else uri.format(secret=folder.secret)
    path = folder(f"{name}.gltf", uri)
    with pytest.raises(linework.LineworkError) as refused:
        linework.Model.open(path)
    message = str(refused.value)
    assert str(path) in message and uri in message and says in message, message
    assert "\n" not in message
    with pytest.raises(linework.LineworkError, match=says):
        linework.inspect(path)
    if name in ("passwd", "http"):
        return  # no such buffer to read / linework fetches nothing, trusted or not
    m = linework.Model.open(path, allow_outside_refs=True)
    assert m.stats["triangles"] == 4
    assert len(m.draw().polylines) > 0


@pytest.mark.parametrize("uri", ["tetra.bin", "./tetra.bin", "sub/tetra.bin", "sub/../tetra.bin"])
def test_buffers_beside_the_model_are_read(folder, uri):
    m = linework.Model.open(folder("ok.gltf", uri))
    assert m.stats["triangles"] == 4 and m.warnings == []


def test_an_outside_material_library_is_a_warning(tmp_path):
    (tmp_path / "x.mtl").write_text("newmtl red\nKd 1 0 0\n")
    models = tmp_path / "a" / "b"
    models.mkdir(parents=True)
    obj = models / "m.obj"
    obj.write_text("mtllib ../../x.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    m = linework.Model.open(obj)
    assert len(m.warnings) == 1
    assert "../../x.mtl" in m.warnings[0] and "climbs out" in m.warnings[0]
    assert linework.Model.open(obj, allow_outside_refs=True).warnings == []


def test_a_model_over_the_triangle_budget_is_refused():
    bracket = "assets/bracket.obj"  # 960 triangles
    assert linework.Model.open(bracket, max_triangles=960).stats["triangles"] == 960
    with pytest.raises(linework.LineworkError, match=r"bracket.obj: 960 triangles, over the budget of 959"):
        linework.Model.open(bracket, max_triangles=959)
    with pytest.raises(linework.LineworkError, match="over the budget"):
        linework.inspect(bracket, max_triangles=100)


def test_the_catalogue_records_refusals_as_errors(folder, tmp_path):
    """bricks (768 triangles) is drawn, bracket (960) is over the budget, and a glTF
    whose buffer is outside its folder is refused: both refusals are errors in the
    index, and the rest of the catalogue goes on."""
    models = folder.models
    for name in ["bricks.obj", "bracket.obj"]:
        (models / name).write_bytes((REPO / "assets" / name).read_bytes())
    folder("outside.gltf", "../outside/secret.bin")
    for f in ["tetra.bin", "link.bin"]:
        os.remove(models / f)
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, str(REPO / "examples" / "catalogue_dask.py"), str(models), str(out),
         "--views", "iso", "--workers", "1", "--max-triangles", "800"],
        capture_output=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr.decode()[-3000:]
    index = {m["model"]: m for m in json.loads((out / "index.json").read_text())["models"]}
    assert sorted(index) == ["bracket.obj", "bricks.obj", "outside.gltf"]
    assert "error" not in index["bricks.obj"] and (out / "bricks-iso.svg").exists()
    assert "960 triangles, over the budget of 800" in index["bracket.obj"]["error"]
    assert "climbs out" in index["outside.gltf"]["error"]
    assert not (out / "bracket-iso.svg").exists()
