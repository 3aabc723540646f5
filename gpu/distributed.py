"""Runs on Dask distributed: a trace's batches, or whole cases, spread over worker processes.

``trace_distributed`` splits a fixed-photon run into contiguous batch ranges, traces each on a
worker (each worker process makes its own headless GL context, gpu/context.py) and merges the
raw tallies on the client in batch order: the result equals ``gf.trace`` with the same settings
bit for bit (gpu/batch_range.py). ``dask_client`` gives the client: one passed in, one connected
to a scheduler ``address`` (a real cluster; dask-jobqueue's SLURMCluster or dask-kubernetes give
such an address), or a LocalCluster of ``workers`` processes with one thread each. Every worker
must import the same greenflux (and so numpy, moderngl) as the client.

Dask is imported here only: ``import greenflux`` and the Blender add-on do not need it.
"""

from __future__ import annotations

import contextlib
import time

from ..core.errors import InputError
from ..core.results.result import TraceResult
from ..core.geometry.scene import Scene
from ..core.settings import TraceSettings
from .batch_range import check_splittable, merge_batches, split_batches, trace_batches


@contextlib.contextmanager
def dask_client(client=None, address=None, workers=2):
    """A ``dask.distributed.Client``: ``client`` itself (left open), one connected to the scheduler
    at ``address`` (closed afterwards), or a new LocalCluster of ``workers`` worker processes with
    one thread each (closed with its client afterwards)."""
    if client is not None and address is not None:
        raise InputError("give a Dask client or a scheduler address, not both")
    if client is not None:
        yield client
        return
    from dask.distributed import Client, LocalCluster
    if address is not None:
        with Client(address) as own:
            yield own
        return
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"workers must be a whole number of worker processes >= 1, got {workers!r}")
    # One thread per worker: each process traces on its own GL context, one batch range at a time.
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as own:
        yield own


def map_as_completed(client, function, shared, items):
    """``function(shared, item)`` for each item as a Dask task, yielding the results as they
    finish; ``shared`` (a scene, a sweep) is shipped to each worker once, not once per task."""
    from dask.distributed import as_completed
    shipped = client.scatter(shared, broadcast=True, hash=False)
    for future in as_completed([client.submit(function, shipped, item, pure=False) for item in items]):
        yield future.result()


def worker_count(client) -> int:
    """Worker processes the client's scheduler knows of now (at least 1)."""
    return max(1, len(client.scheduler_info().get("workers", {})))


def trace_distributed(scene: Scene, *, photons=None, seed=1, max_depth=10, wavelengths=(300, 800, 5),
                      min_power=0.0, roulette=0.0, spectral="auto", batches=16, dispatch_photons=1 << 18,
                      stratified=True, target_error=None, time_limit=None, components=None,
                      client=None, address=None, workers=2, tasks=None) -> TraceResult:
    """``gf.trace`` on a Dask cluster: the same arguments and the same result bit for bit, with the
    batches traced on the workers (module docstring). ``tasks``: batch ranges to trace (default:
    one per worker, at most ``batches``). ``timings["trace_s"]`` adds up the workers' trace seconds,
    ``timings["total_s"]`` is the wall-clock time of the call and ``timings["tasks"]`` the ranges.

    Target-accuracy runs (``target_error``, ``time_limit``) raise InputError: they cannot be split.
    ``components`` traces each lamp group distributed in turn, as ``gf.trace`` does locally.
    """
    options = dict(max_depth=max_depth, min_power=min_power, roulette=roulette, spectral=spectral,
                   batches=batches, dispatch_photons=dispatch_photons, stratified=stratified,
                   target_error=target_error, time_limit=time_limit)
    with dask_client(client, address, workers) as dask:
        def run(sub, *, photons, seed, wavelengths, **opts):
            return _trace_on(dask, sub, photons, seed, wavelengths, opts, tasks)
        if components is not None:
            from .component_trace import trace_components
            return trace_components(scene, components, run, photons=photons, seed=seed, wavelengths=wavelengths,
                                    **options)
        return run(scene, photons=photons, seed=seed, wavelengths=wavelengths, **options)


def _trace_on(client, scene: Scene, photons, seed, wavelengths, options: dict, tasks) -> TraceResult:
    t0 = time.perf_counter()
    settings = TraceSettings.make(photons, options["max_depth"], seed, wavelengths, options["min_power"],
                                  options["roulette"], options["spectral"], options["batches"],
                                  options["dispatch_photons"], target_error=options["target_error"],
                                  time_limit=options["time_limit"], stratified=options["stratified"])
    check_splittable(settings)
    scene.check_traceable()
    if tasks is not None and (isinstance(tasks, bool) or not isinstance(tasks, int) or tasks < 1):
        raise InputError(f"tasks must be a whole number >= 1, got {tasks!r}")
    ranges = split_batches(settings.batches, tasks or worker_count(client))
    parts = list(map_as_completed(client, _trace_range, (scene, settings), ranges))
    result = merge_batches(scene, settings, parts)  # in batch order, whatever order they finished in
    result.timings["total_s"] = time.perf_counter() - t0
    result.timings["tasks"] = len(ranges)
    return result


def _trace_range(run: tuple, batch_range: tuple):
    """On a worker: trace one batch range of ``run`` = (scene, settings)."""
    scene, settings = run
    return trace_batches(scene, settings, *batch_range)
