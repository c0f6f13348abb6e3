"""The Blender add-on, installed into Blender from its zip and run headless
(``blender/tests/test_addon.py`` holds the checks inside Blender), and its packaging.
Without Blender the first skips with a notice; under CI it fails instead."""

import importlib.util
import json
import os
import pathlib
import shutil
import subprocess

import pytest

import linework
from conftest import REPO, SHARED, cli_path


def blender() -> str:
    """Blender's executable; without it the test skips with a notice (fails under CI)."""
    path = shutil.which("blender")
    if path is None:
        notice = "blender is missing (Debian: apt-get install blender python3-numpy)"
        if os.environ.get("CI"):
            pytest.fail(notice)
        pytest.skip(notice)
    return path


def load_build_script():
    spec = importlib.util.spec_from_file_location("blender_build", REPO / "blender" / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def addon_zip(tmp_path: pathlib.Path) -> pathlib.Path:
    """The add-on zip as ``blender/build.py`` makes it, with this installed linework."""
    build = load_build_script()
    package = pathlib.Path(linework.__file__).resolve().parent
    return build.addon_zip(tmp_path / "linework_blender.zip", build.installed_package_files(package))


def run_blender(script: pathlib.Path, config: dict, tmp_path: pathlib.Path):
    config_path = tmp_path / "config.json"
    config_path.write_text(json.dumps(config))
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(tmp_path / "scripts"))
    return subprocess.run(
        [blender(), "-b", "--factory-startup", "--python-exit-code", "1", "--python", str(script), "--", str(config_path)],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )


def test_the_addon_draws_what_the_cli_draws_where_blender_projects(tmp_path):
    blender()  # skips (or fails under CI) before any work without Blender
    out = tmp_path / "out"
    out.mkdir()
    config = {
        "addon": str(addon_zip(tmp_path)),
        "cli": str(cli_path()),
        "car": str(SHARED / "ldraw-car.obj"),
        "out": str(out),
    }
    run = run_blender(REPO / "blender" / "tests" / "test_addon.py", config, tmp_path)
    print(run.stdout[-4000:])
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "blender add-on: all checks passed" in run.stdout


def test_the_extension_manifest_names_its_wheel(tmp_path):
    """The 4.2+ extension zip: manifest (valid TOML, the wheel it lists inside, its
    platform, a tagline Blender's checks accept), add-on."""
    import zipfile

    tomllib = pytest.importorskip("tomllib")  # Python 3.11+

    build = load_build_script()
    wheel = tmp_path / "linework-0.1.0-cp39-abi3-linux_x86_64.whl"
    with zipfile.ZipFile(wheel, "w") as z:
        z.writestr("linework/__init__.py", "")
    ext = build.extension_zip(tmp_path / "ext.zip", wheel)
    with zipfile.ZipFile(ext) as z:
        manifest = tomllib.loads(z.read("blender_manifest.toml").decode())
        names = set(z.namelist())
    assert manifest["type"] == "add-on" and manifest["blender_version_min"] == "4.2.0"
    assert manifest["wheels"] == [f"./wheels/{wheel.name}"]
    assert manifest["platforms"] == ["linux-x64"]
    assert len(manifest["tagline"]) <= 64 and manifest["tagline"][-1].isalnum()
    assert {"__init__.py", "camera.py", "scene.py", "export.py", f"wheels/{wheel.name}"} <= names


def test_the_addon_versions_agree():
    """bl_info, the extension manifest and the Python package carry one version."""
    import ast

    tomllib = pytest.importorskip("tomllib")  # Python 3.11+

    source = (REPO / "blender" / "linework_blender" / "__init__.py").read_text()
    bl_info = next(
        ast.literal_eval(node.value)
        for node in ast.parse(source).body
        if isinstance(node, ast.Assign) and node.targets[0].id == "bl_info"
    )
    manifest = tomllib.loads((REPO / "blender" / "linework_blender" / "blender_manifest.toml").read_text())
    assert ".".join(map(str, bl_info["version"])) == manifest["version"] == linework.__version__
