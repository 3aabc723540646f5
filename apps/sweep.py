"""``python -m greenflux sweep SWEEP.toml --out DIR``: every case of a sweep file traced, one table.

Each case (core/sweep/sweep_file.py) is built by the sweep's scene builder (a registered one,
core/sweep/scene_registry.py; the parsed sweep carries it to Dask workers) and traced with its [trace]
settings, here one after another, or as one Dask task per case on a cluster (``--address`` of a
scheduler, or ``--workers N`` for a LocalCluster of N processes; gpu/distributed.py). A case that
the builder or the tracer refuses (InputError: a night-time date, an unknown preset) gets a row
with its message and no figures; the others go on. The table (core/sweep/sweep_table.py) is written to
DIR/results.csv and DIR/results.md.

Exit codes: 0 done; 1 a case failed or no usable GL context; 2 a bad sweep file, nothing traced.
"""

from __future__ import annotations

import sys
import time

from ..core.errors import GLContextError, InputError
from ..core.sweep.sweep_file import Sweep, SweepCase, read_sweep, value_text
from ..core.sweep.sweep_table import case_figures, write_tables

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def run_case(sweep: Sweep, case: SweepCase) -> dict:
    """Build and trace one case, in this process or on a Dask worker, and return its table row."""
    from ..gpu.batch_range import GL_LOCK
    from ..gpu.tracer import trace
    t0 = time.perf_counter()
    row = {"case": case.index + 1, **case.values}
    try:
        scene = sweep.load_builder()(**sweep.builder_kwargs(case))
        with GL_LOCK:  # one GL context per process: a worker's threads take turns
            result = trace(scene, **sweep.trace)
        row.update(case_figures(result, sweep.plants))
    except InputError as exc:
        row["error"] = str(exc)
    row["time_s"] = time.perf_counter() - t0
    return row


def check_builder(sweep: Sweep):
    """InputError unless the sweep names a registered builder that takes its [scene] and [axes]
    keywords (checked before tracing; read_sweep checks it too, a Sweep made in Python may not)."""
    sweep.check_builder()


def run_sweep(sweep: Sweep, out_dir, *, client=None, address=None, workers=0, log=None):
    """Trace every case and write the tables; returns (rows in case order, (csv path, md path)).
    Without ``client``, ``address`` or ``workers`` the cases run here one after another; ``log``
    (e.g. ``print``) hears one line per finished case."""
    check_builder(sweep)
    cases = sweep.cases()
    rows = []

    def done(row):
        rows.append(row)
        if log is not None:
            values = ", ".join(f"{k}={value_text(row[k])}" for k in sweep.axes)
            outcome = f"error: {row['error']}" if row.get("error") else f"{row['time_s']:.1f} s"
            log(f"case {row['case']}/{len(cases)} ({values}): {outcome}")

    if client is None and address is None and not workers:
        for case in cases:
            done(run_case(sweep, case))
    else:
        from ..gpu.distributed import dask_client, map_as_completed
        with dask_client(client, address, workers or 2) as dask:
            for row in map_as_completed(dask, run_case, sweep, cases):
                done(row)
    rows.sort(key=lambda r: r["case"])
    return rows, write_tables(sweep, rows, out_dir)


def main(path, out_dir, address=None, workers=0) -> int:
    """The command (module docstring)."""
    try:
        sweep = read_sweep(path)
        check_builder(sweep)
    except InputError as exc:
        print(f"greenflux sweep: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    log = lambda line: print(line, file=sys.stderr, flush=True)  # noqa: E731
    log(f"{sweep.name}: {len(sweep.cases())} cases"
        + (f" on the Dask scheduler {address}" if address else f" on {workers} local Dask workers" if workers else ""))
    try:
        rows, (csv_path, md_path) = run_sweep(sweep, out_dir, address=address, workers=workers, log=log)
    except GLContextError as exc:
        print(f"greenflux sweep: {exc}", file=sys.stderr)
        return EXIT_FAILED
    failed = [r for r in rows if r.get("error")]
    print(f"results: {csv_path}, {md_path}" + (f" ({len(failed)} case(s) failed)" if failed else ""))
    return EXIT_FAILED if failed else EXIT_OK
