"""Draws a catalogue with Dask: one task per model, each model prepared once and drawn
from every view; OUT_DIR/STEM-VIEW.svg and OUT_DIR/index.json.

    python examples/catalogue_dask.py MODELS_DIR OUT_DIR --views iso,front,top [--address ADDR]

Without --address a local cluster starts with one single-threaded worker process per
core (--workers N). One model that fails is an "error" in the index; the rest go on.
"""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import catalogue_common as common  # noqa: E402


def main() -> None:
    import cloudpickle
    from dask.distributed import Client, LocalCluster, as_completed

    args = common.arguments("Dask")
    paths = common.models(args.models_dir)
    # The task is shipped by value, so the workers need linework but not this folder.
    cloudpickle.register_pickle_by_value(common)
    if args.address:
        client, cluster, workers = Client(args.address), None, args.address
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client, workers = Client(cluster), args.workers
    catalogue = common.Catalogue(args.out_dir, paths, args.views, "dask", workers)
    futures = {
        client.submit(
            common.draw_model, p, args.views, args.hidden, args.max_triangles,
            args.allow_outside_refs, pure=False,
        ): p
        for p in paths
    }
    for future in as_completed(futures):
        try:
            entry = future.result()
        except Exception as e:  # a worker that died with its task
            path = futures[future]
            entry = {"model": pathlib.Path(path).name, "stem": pathlib.Path(path).stem,
                     "error": f"task failed: {e}"}
        catalogue.add(entry)
    catalogue.finish()
    client.close()
    if cluster is not None:
        cluster.close()


if __name__ == "__main__":
    main()
