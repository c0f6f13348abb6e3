#!/usr/bin/env python3
"""Prints the README's performance table, measured, as Markdown.

    scripts/perf_table.py [--bin BIN]... [--runs N] [--later K] [--meshes LIST]

For each mesh it runs the `linework` binary BIN (default: target/release/linework) as a
user would and reads what `draw --timings` prints on stderr:

  (a) `draw MESH -o one.svg --timings`: one view drawn alone. Gives the whole process's
      wall time and peak memory (the child's maximum resident size), the preparing
      stages, the intersection walk of a view drawn alone, and the first view.
  (b) `draw MESH --view iso,iso -o two-{n}.svg --timings`: two views of one model.
      Gives the full intersection walk (a model asked for several views finds them all).
  (c) the same with 2 + K views. What the K further views add to (b)'s views, divided
      by K, is the cost of a later view: its lines on all cores and its SVG written,
      as in a turntable or a sheet.

and once, untimed (it also warms the file cache), `draw MESH --view iso,iso --format json`
for the work counts of a later view (`stats` in the JSON: candidate edges, rays).

Columns:
  triangles       the triangles of the file (drawn + dropped as degenerate or duplicate)
  load + prepare  load + weld + the longer of edge table and BVH (they run side by side)
  intersections   the walk of a view drawn alone (it skips what the view's occlusion
                  buffer proves hidden), and in brackets the full walk of a model asked
                  for several views
  first view      classify → visibility → chain of (a), its piercing queries included
  later view      from (b) and (c), as above
  whole process   wall time of (a), start to exit
  peak memory     the maximum resident size of (a), MiB = 2^20 bytes, and its ratio to
                  the OBJ's size
  candidates, rays  per later view (JSON `stats`)

The files are written to a tmpfs (/dev/shm) where there is one: `draw` syncs every file
it writes, and the disk's latency is not what the table measures. Every figure is the
median of --runs runs. With several --bin, each run of each
measurement alternates the binaries (in turn A B, then B A, ...), so that drift of the
machine's speed, which can be twofold between hours on a shared machine, falls on both
alike; the tables of each binary follow, then their ratios to the first. The machine
(cores, CPU model, load average) is printed under the tables.

Standard library only; Linux (peak memory from wait4's resource usage).
"""

import argparse
import json
import os
import re
import shlex
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

# The meshes of the README's table: a small CAD part, two scans, a small and a large
# LEGO assembly (paths relative to the repository's root).
MESHES = [
    "assets/bracket.obj",
    "../shared/meshes/stanford-bunny.obj",
    "../shared/meshes/ldraw-car.obj",
    "../shared/meshes/stanford-dragon.obj",
    "../shared/meshes/ldraw-10174-at-st.obj",
]

LINE = re.compile(r"^  (\S(?:.*?\S)?)\s+(-?[\d.]+) ms(.*)$")


def parse_timings(stderr):
    """`--timings` output → (stages {name: ms}, views [ms per view]).

    One view: a line per stage, `per view` and `total`. Several: the preparing stages, a
    line per view (`NAME  X ms per view (classify → chain), write …`) and `total`."""
    stages, views = {}, []
    for line in stderr.splitlines():
        m = LINE.match(line)
        if not m:
            continue
        name, ms, rest = m.group(1), float(m.group(2)), m.group(3)
        if rest.lstrip().startswith("per view"):
            views.append(ms)
        else:
            stages[name] = ms
    return stages, views


def run(cmd):
    """Runs `cmd`, returns (wall seconds, peak resident KiB, stderr)."""
    with tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        pid = os.posix_spawn(cmd[0], cmd, os.environ, file_actions=[
            (os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0),
            (os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
            (os.POSIX_SPAWN_DUP2, err.fileno(), 2),
        ])
        _, status, usage = os.wait4(pid, 0)
        wall = time.perf_counter() - start
        err.seek(0)
        text = err.read().decode("utf-8", "replace")
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"perf_table: {shlex.join(cmd)} exited with {code}:\n{text}")
    return wall, usage.ru_maxrss, text


def prepare_ms(stages):
    return stages["load"] + stages["weld"] + max(stages["adjacency"], stages["bvh"])


def views_span(stages):
    """The wall time of a run after its model is prepared: its views, the intersection
    walk and the writing."""
    return stages["total"] - prepare_ms(stages)


def measure_once(bins, mesh, out, later, order):
    """One round of (a), (b), (c) for every binary, alternated in `order` (indices
    into `bins`); a row per binary."""
    iso = lambda n: ",".join(["iso"] * n)
    runs = {
        "one": lambda b: [b, "draw", mesh, "-o", f"{out}/one.svg", "--timings"],
        "two": lambda b: [b, "draw", mesh, "--view", iso(2),
                          "-o", f"{out}/two-{{n}}.svg", "--timings"],
        "many": lambda b: [b, "draw", mesh, "--view", iso(2 + later),
                           "-o", f"{out}/many-{{n}}.svg", "--timings"],
    }
    got = [{} for _ in bins]
    for kind, cmd in runs.items():
        for i in order:
            got[i][kind] = run(cmd(bins[i]))
    rows = []
    for g in got:
        wall, rss, err = g["one"]
        one, one_views = parse_timings(err)
        two, _ = parse_timings(g["two"][2])
        many, _ = parse_timings(g["many"][2])
        rows.append({
            "prepare": prepare_ms(one),
            "ix_alone": one["intersections"],
            "ix_all": two["intersections"],
            "first": one["per view"] if "per view" in one else one_views[0],
            "later": (views_span(many) - views_span(two)) / later,
            "whole": wall * 1e3,
            "peak": rss / 1024,
        })
    return rows


def work_counts(b, mesh, out):
    """A later view's counts from the JSON's `stats` (untimed)."""
    run([b, "draw", mesh, "--view", "iso,iso", "--format", "json",
         "-o", f"{out}/stats-{{n}}.json"])
    with open(f"{out}/stats-2.json") as f:
        s = json.load(f)["stats"]
    return {
        "triangles": s["triangles"] + s["degenerate_triangles"],
        "candidates": s["candidate_edges"],
        "rays": s["rays"],
    }


def fmt_ms(x):
    if x >= 1000:
        return f"{x / 1000:.2f} s"
    if abs(x) >= 100:
        return f"{x:.0f} ms"
    return f"{x:.1f} ms"  # (--timings prints tenths)


def times(x):
    return f"{x:.0f}×" if x >= 10 else f"{x:.1f}×"


def table(rows):
    out = [
        "| mesh | triangles | load + prepare | intersections (all) | first view "
        "| later view | whole process | peak memory | candidates | rays |",
        "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for name, r in rows:
        out.append(
            f"| `{name}` | {r['triangles']:,} | {fmt_ms(r['prepare'])} "
            f"| {fmt_ms(r['ix_alone'])} ({fmt_ms(r['ix_all'])}) | {fmt_ms(r['first'])} "
            f"| **{fmt_ms(r['later'])}** | **{fmt_ms(r['whole'])}** "
            f"| {r['peak']:.0f} MiB ({times(r['peak'] * 2**20 / r['obj_bytes'])}) "
            f"| {r['candidates']:,} | {r['rays']:,} |"
        )
    return "\n".join(out)


def ratio_table(rows, base_rows):
    keys = ["prepare", "ix_alone", "ix_all", "first", "later", "whole", "peak", "rays"]
    out = [
        "| mesh | load + prepare | intersections | intersections (all) | first view "
        "| later view | whole process | peak memory | rays |",
        "|---|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for (name, r), (_, a) in zip(rows, base_rows):
        cells = [f"{r[k] / a[k]:.2f}" if a[k] else "—" for k in keys]
        out.append(f"| `{name}` | " + " | ".join(cells) + " |")
    return "\n".join(out)


def pick_meshes(spec):
    if not spec:
        return MESHES
    picked = []
    for item in spec.split(","):
        matches = [m for m in MESHES if item in Path(m).name]
        if Path(item).is_file():
            picked.append(str(Path(item).resolve()))
        elif (REPO / item).is_file():
            picked.append(item)
        elif len(matches) == 1:
            picked.append(matches[0])
        else:
            sys.exit(f"perf_table: --meshes {item!r}: not a file, and names "
                     f"{len(matches)} of the default meshes")
    return picked


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count()} cores (nproc), {model}"


def main():
    p = argparse.ArgumentParser(
        description="Print the README's performance table (Markdown), measured.",
        epilog="Example: scripts/perf_table.py --bin old/linework --bin "
               "target/release/linework --runs 5 --meshes bunny,dragon",
    )
    p.add_argument("--bin", action="append", metavar="BIN",
                   help="linework binary; give two to compare them run by run "
                        "(default: target/release/linework)")
    p.add_argument("--runs", type=int, default=3, metavar="N",
                   help="runs of each measurement, medians reported (default 3)")
    p.add_argument("--later", type=int, default=4, metavar="K",
                   help="further views timed for the later view (default 4)")
    p.add_argument("--meshes", metavar="LIST",
                   help="comma-separated paths, or parts of the default meshes' names "
                        "(bunny,at-st); default: " + ", ".join(Path(m).name for m in MESHES))
    args = p.parse_args()
    bins = [str(Path(b).resolve()) for b in (args.bin or ["target/release/linework"])]
    for b in bins:
        if not os.access(b, os.X_OK):
            sys.exit(f"perf_table: {b} is not an executable")
    if args.runs < 1 or args.later < 1:
        sys.exit("perf_table: --runs and --later must be at least 1")
    meshes = pick_meshes(args.meshes)
    os.chdir(REPO)
    load_start = os.getloadavg()[0]
    results = [[] for _ in bins]
    # Outputs into memory where there is a tmpfs: `draw` syncs each file it writes, and
    # the disk's latency is not what this table measures.
    shm = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None
    with tempfile.TemporaryDirectory(prefix="perf_table-", dir=shm) as out:
        for mesh in meshes:
            name = Path(mesh).name
            counts = [work_counts(b, mesh, out) for b in bins]
            rounds = []
            for r in range(args.runs):
                order = list(range(len(bins)))
                if r % 2:
                    order.reverse()
                print(f"perf_table: {name}, run {r + 1} of {args.runs}",
                      file=sys.stderr, flush=True)
                rounds.append(measure_once(bins, mesh, out, args.later, order))
            for i in range(len(bins)):
                med = {k: statistics.median(rd[i][k] for rd in rounds)
                       for k in rounds[0][i]}
                med.update(counts[i], obj_bytes=os.path.getsize(mesh))
                results[i].append((name, med))
    load_end = os.getloadavg()[0]

    label = lambda i: chr(ord("A") + i) if i < 26 else str(i + 1)
    for i, b in enumerate(bins):
        if len(bins) > 1:
            print(f"{label(i)}: `{b}`\n")
        print(table(results[i]))
        print()
    for i in range(1, len(bins)):
        print(f"{label(i)} / A:\n")
        print(ratio_table(results[i], results[0]))
        print()
    print(f"Machine: {machine()}; load average {load_start:.1f} at the start, "
          f"{load_end:.1f} at the end. "
          + (f"Medians of {args.runs} runs" if args.runs > 1 else "One run")
          + (", the binaries alternated" if len(bins) > 1 else "")
          + f"; later view over {args.later} further views; default iso view at "
          "1024 × 1024 px, default kinds.")


if __name__ == "__main__":
    main()
