"""Packages the Blender add-on: in, the add-on's source (``linework_blender/``) and the
linework package (a wheel built from ``python/``, or an installed copy); out, in
``dist/``:

- ``linework_blender-VERSION.zip``, for Blender 3.x and 4.x (Edit > Preferences >
  Add-ons > Install), with the linework package unpacked into ``vendor/``;
- ``linework_blender-VERSION-extension.zip``, a Blender 4.2+ extension
  (``blender_manifest.toml`` with the abi3 wheel under ``wheels/``).

Usage: ``python blender/build.py [--wheel FILE] [--out DIR]``; without ``--wheel`` it
builds one with ``pip wheel ./python`` (maturin, which needs cargo).
"""

import argparse
import glob
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import zipfile

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent
ADDON = HERE / "linework_blender"
MANIFEST = (ADDON / "blender_manifest.toml").read_text()
VERSION = re.search(r'^version = "([^"]+)"', MANIFEST, re.M).group(1)


def addon_sources():
    """The add-on's own files: (path on disk, name inside the add-on)."""
    for path in sorted(ADDON.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and path.name != "blender_manifest.toml":
            yield path, path.relative_to(ADDON).as_posix()


def addon_zip(out: pathlib.Path, linework_files) -> pathlib.Path:
    """The classic add-on zip: ``linework_blender/`` with ``vendor/linework/``.
    ``linework_files`` yields (bytes, path inside the linework package)."""
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for path, name in addon_sources():
            z.write(path, f"linework_blender/{name}")
        z.writestr("linework_blender/vendor/__init__.py", "")
        for data, name in linework_files:
            z.writestr(f"linework_blender/vendor/linework/{name}", data)
    return out


def wheel_package_files(wheel: pathlib.Path):
    """The files of the ``linework`` package inside a wheel."""
    with zipfile.ZipFile(wheel) as z:
        for name in z.namelist():
            if name.startswith("linework/") and not name.endswith("/"):
                yield z.read(name), name[len("linework/"):]


def installed_package_files(package_dir: pathlib.Path):
    """The files of an installed ``linework`` package (its folder)."""
    for path in sorted(package_dir.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts:
            yield path.read_bytes(), path.relative_to(package_dir).as_posix()


def blender_platform(wheel_name: str) -> str:
    """Blender's name for the platform of a wheel (its file name's last tag)."""
    tag = wheel_name[: -len(".whl")].split("-")[-1]
    arch = "arm64" if tag.endswith(("arm64", "aarch64")) else "x64"
    for prefix, system in (("manylinux", "linux"), ("linux", "linux"), ("macosx", "macos"), ("win", "windows")):
        if tag.startswith(prefix):
            return f"{system}-{arch}"
    raise SystemExit(f"{wheel_name}: no Blender platform for the wheel's tag {tag}")


def manifest(wheel_name: str) -> str:
    """``blender_manifest.toml`` of the extension: the template with its wheel and that
    wheel's platform."""
    return MANIFEST.replace("WHEEL", f"./wheels/{wheel_name}").replace("PLATFORM", blender_platform(wheel_name))


def extension_zip(out: pathlib.Path, wheel: pathlib.Path) -> pathlib.Path:
    """The Blender 4.2+ extension: the add-on at the top, its manifest, the wheel."""
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for path, name in addon_sources():
            z.write(path, name)
        z.writestr("blender_manifest.toml", manifest(wheel.name))
        z.write(wheel, f"wheels/{wheel.name}")
    return out


def build_wheel(folder: pathlib.Path) -> pathlib.Path:
    """Builds the abi3 wheel of ``python/`` into ``folder``."""
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(folder), str(REPO / "python")],
        check=True,
    )
    (wheel,) = glob.glob(str(folder / "linework-*.whl"))
    return pathlib.Path(wheel)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--wheel", type=pathlib.Path, help="a linework wheel (default: build one)")
    parser.add_argument("--out", type=pathlib.Path, default=REPO / "dist", help="output folder")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        wheel = args.wheel or build_wheel(pathlib.Path(tmp))
        classic = addon_zip(args.out / f"linework_blender-{VERSION}.zip", wheel_package_files(wheel))
        extension = extension_zip(args.out / f"linework_blender-{VERSION}-extension.zip", wheel)
        if not args.wheel:
            os.replace(wheel, args.out / wheel.name)
    print(classic)
    print(extension)


if __name__ == "__main__":
    main()
