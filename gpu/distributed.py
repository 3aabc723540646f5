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
from ..core.results.result_sum import sum_results
from .batch_range import check_splittable, merge_batches, split_batches, trace_batches
from .tracer import settings_given, split_components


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


def trace_distributed(scene: Scene, photons=None, *, components=None, settings: TraceSettings | None = None,
                      client=None, address=None, workers=2, tasks=None, **options) -> TraceResult:
    """``gf.trace`` on a Dask cluster: the same settings (``options`` by name, or ``settings``)
    and the same result bit for bit, with the batches traced on the workers (module docstring).
    ``tasks``: batch ranges to trace (default: one per worker, at most ``batches``).
    ``timings["trace_s"]`` adds up the workers' trace seconds, ``timings["total_s"]`` is the
    wall-clock time of the call and ``timings["tasks"]`` the ranges.

    Target-accuracy runs (``target_error``, ``time_limit``) raise InputError: they cannot be split.
    ``components`` traces each light component distributed in turn, split as ``gf.trace`` splits
    them (gpu/tracer.py split_components).
    """
    settings = settings_given(settings, photons, options)
    check_splittable(settings)
    if tasks is not None and (isinstance(tasks, bool) or not isinstance(tasks, int) or tasks < 1):
        raise InputError(f"tasks must be a whole number >= 1, got {tasks!r}")
    with dask_client(client, address, workers) as dask:
        if components is None:
            return _trace_on(dask, scene, settings, tasks)
        parts = split_components(scene, settings, components)
        return sum_results({name: _trace_on(dask, part.scene, part.settings, tasks) for name, part in parts.items()})


def _trace_on(client, scene: Scene, settings: TraceSettings, tasks) -> TraceResult:
    t0 = time.perf_counter()
    scene.check_traceable()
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
