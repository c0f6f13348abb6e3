"""What the Dask and Ray catalogue examples share: the arguments, the task that draws one
model from every view, and the index. The task runs on a worker; it reads the model from
its path (so MODELS_DIR must be visible to the workers, e.g. on a shared file system) and
returns the SVGs, which the client writes to OUT_DIR."""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time
from typing import Any, Dict, List, Optional

EXTENSIONS = {".obj", ".stl", ".ply", ".gltf", ".glb"}


def arguments(engine: str) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description=f"Draw every model of MODELS_DIR from each view with linework, one {engine} task per model."
    )
    p.add_argument("models_dir", metavar="MODELS_DIR")
    p.add_argument("out_dir", metavar="OUT_DIR")
    p.add_argument("--views", default="iso,front,top", help="comma separated presets (default iso,front,top)")
    p.add_argument("--address", help=f"a running {engine} cluster (default: start a local one)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="workers of the local cluster (default: one per core)")
    p.add_argument("--hidden", default="hide", choices=["hide", "dashed", "show"])
    p.add_argument("--max-triangles", type=int, metavar="N",
                   help="refuse a model of more than N triangles (recorded as its error in index.json)")
    p.add_argument("--allow-outside-refs", action="store_true",
                   help="let models refer to files outside MODELS_DIR's folders (trusted models only)")
    args = p.parse_args()
    args.views = [v.strip() for v in args.views.split(",") if v.strip()]
    return args


def models(models_dir: str) -> List[str]:
    """The mesh files directly in `models_dir`, by name."""
    names = sorted(n for n in os.listdir(models_dir) if pathlib.Path(n).suffix.lower() in EXTENSIONS)
    if not names:
        sys.exit(f"{models_dir}: no .obj, .stl, .ply, .gltf or .glb files")
    return [os.path.join(models_dir, n) for n in names]


def draw_model(
    path: str,
    views: List[str],
    hidden: str = "hide",
    max_triangles: Optional[int] = None,
    allow_outside_refs: bool = False,
) -> Dict[str, Any]:
    """Opens `path` once and draws it from every view: the index entry, with the SVGs
    under "svg" (the client writes them), or the error of a model that failed (one over
    `max_triangles`, one whose references leave its folder, a broken file). The models
    are untrusted: each reads only the files beside it unless `allow_outside_refs`."""
    import linework

    started = time.perf_counter()
    entry: Dict[str, Any] = {"model": os.path.basename(path), "stem": pathlib.Path(path).stem}
    try:
        model = linework.Model.open(
            path, max_triangles=max_triangles, allow_outside_refs=allow_outside_refs
        )
        opened = time.perf_counter()
        entry["stats"] = model.stats
        entry["views"] = {}
        svgs = {}
        for view in views:
            t = time.perf_counter()
            drawing = model.draw(view=view, hidden=hidden)
            svgs[view] = drawing.svg()
            entry["views"][view] = {
                "polylines": len(drawing.polylines),
                "rays": drawing.stats["rays"],
                "ms": round((time.perf_counter() - t) * 1000, 1),
            }
        entry["timings_ms"] = {
            "open": round((opened - started) * 1000, 1),
            "draw": round((time.perf_counter() - opened) * 1000, 1),
        }
        entry["svg"] = svgs
    except linework.LineworkError as e:
        entry["error"] = str(e)
    return entry


def write_atomically(path: pathlib.Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


class Catalogue:
    """Collects the entries as they come in: writes each model's SVGs, shows progress,
    and writes OUT_DIR/index.json at the end."""

    def __init__(self, out_dir: str, paths: List[str], views: List[str], engine: str, workers: Any):
        self.out = pathlib.Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.paths = paths
        self.views = views
        self.engine = engine
        self.workers = workers
        self.entries: List[Dict[str, Any]] = []
        self.started = time.perf_counter()
        stems = [pathlib.Path(p).stem for p in paths]
        self.clash = {s for s in stems if stems.count(s) > 1}

    def add(self, entry: Dict[str, Any]) -> None:
        svgs = entry.pop("svg", {})
        # Two models of one stem (bunny.obj, bunny.stl) keep their whole names.
        stem = entry["model"] if entry["stem"] in self.clash else entry["stem"]
        for view, svg in svgs.items():
            name = f"{stem}-{view}.svg"
            write_atomically(self.out / name, svg)
            entry["views"][view]["file"] = name
        self.entries.append(entry)
        n, total = len(self.entries), len(self.paths)
        status = "error: " + entry["error"] if "error" in entry else f"{len(svgs)} views"
        elapsed = time.perf_counter() - self.started
        print(f"[{n}/{total}] {elapsed:6.1f} s  {entry['model']}: {status}", file=sys.stderr, flush=True)

    def finish(self) -> Dict[str, Any]:
        seconds = time.perf_counter() - self.started
        self.entries.sort(key=lambda e: e["model"])
        index = {
            "engine": self.engine,
            "workers": self.workers,
            "views": self.views,
            "models": self.entries,
            "summary": {
                "models": len(self.entries),
                "failed": sum("error" in e for e in self.entries),
                "svg_files": sum(len(e.get("views", {})) for e in self.entries),
                "seconds": round(seconds, 2),
                "models_per_minute": round(len(self.entries) / seconds * 60, 1) if seconds > 0 else None,
            },
        }
        write_atomically(self.out / "index.json", json.dumps(index, indent=1) + "\n")
        s = index["summary"]
        print(
            f"{s['models']} models ({s['failed']} failed), {s['svg_files']} SVGs in {s['seconds']} s: "
            f"{s['models_per_minute']} models a minute -> {self.out / 'index.json'}",
            file=sys.stderr,
        )
        return index
