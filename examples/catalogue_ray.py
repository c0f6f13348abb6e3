"""Draws a catalogue with Ray: one task per model, each model prepared once and drawn
from every view; OUT_DIR/STEM-VIEW.svg and OUT_DIR/index.json.

    python examples/catalogue_ray.py MODELS_DIR OUT_DIR --views iso,front,top [--address ADDR]

Without --address a local Ray starts with one CPU per core (--workers N); each task takes
one. One model that fails is an "error" in the index; the rest go on.
"""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import catalogue_common as common  # noqa: E402


def main() -> None:
    import ray
    from ray import cloudpickle

    args = common.arguments("Ray")
    paths = common.models(args.models_dir)
    cloudpickle.register_pickle_by_value(common)
    if args.address:
        ray.init(address=args.address)
        workers = args.address
    else:
        ray.init(num_cpus=args.workers, include_dashboard=False, log_to_driver=False)
        workers = args.workers
    task = ray.remote(num_cpus=1, max_retries=1)(common.draw_model)
    catalogue = common.Catalogue(args.out_dir, paths, args.views, "ray", workers)
    pending = {
        task.remote(p, args.views, args.hidden, args.max_triangles, args.allow_outside_refs): p
        for p in paths
    }
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            path = pending.pop(ref)
            try:
                entry = ray.get(ref)
            except Exception as e:  # a worker that died with its task
                entry = {"model": pathlib.Path(path).name, "stem": pathlib.Path(path).stem,
                         "error": f"task failed: {e}"}
            catalogue.add(entry)
    catalogue.finish()
    ray.shutdown()


if __name__ == "__main__":
    main()
