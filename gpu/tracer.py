"""The one way to compose traces: ``trace()`` makes the job, runs its batches and returns its result.

A trace is a :class:`~greenflux.gpu.trace_job.TraceJob` (the GPU-free accumulator of
gpu/accumulator.py with a batch tracer, gpu/batch_tracer.py, on this process's GL context) or,
split into light components, a :class:`ComponentJob` of one TraceJob per component with the same
interface. :func:`make_job` makes either from one :class:`~greenflux.core.settings.TraceSettings`
value; ``gf.trace``, the Blender operator (operators/trace.py) and the command line
(apps/batch.py) drive that job batch by batch, and Dask workers trace batch ranges of each part
(gpu/distributed.py, merged by the accumulator: gpu/batch_range.py).

Light components (:func:`split_components`): each group of lamps is traced as the same meshes and
sensors with only its lamps, with photons in proportion to its share of the emitted power (each
photon then carries the same power as in a joint trace: the sum has the variance of one trace of
all lamps, less the lamp-choice noise), its own seed and an equal share of a time limit. The groups
are independent, so their figures and variances add (core/results/result_sum.py):
``result.components[name]`` holds each part, the result itself their sum.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ..core.errors import InputError
from ..core.geometry.scene import Scene
from ..core.results.result import TraceResult
from ..core.results.result_sum import sum_results
from ..core.settings import MAX_SEED, TraceSettings
from . import estimate
from .accumulator import TraceAccumulator
from .context import get_context
from .trace_job import TraceJob

_SEED_STEP = 0x9E3779B97F4A7C15  # golden-ratio increment (Steele, Lea & Flood 2014): distinct streams
MIN_PART_PHOTONS = 64


def trace(scene: Scene, photons=None, *, components=None, settings: TraceSettings | None = None, context=None,
          count_traversal=False, long_trace_s=estimate.LONG_TRACE_S, host_memory_limit=None,
          gpu_memory_limit=None, **options) -> TraceResult:
    """Trace ``photons`` photons (default 10^6) through ``scene``; with ``target_error`` (e.g.
    0.01) and/or ``time_limit`` (s) trace until the ``target`` figure's relative standard error
    is at most ``target_error``, the time is up, or ``photons`` (then an upper bound, default
    10^9) are traced: ``res.target_met``, ``res.rel_error``, ``res.photons`` and
    ``res.stop_reason`` say how it ended. ``options`` are the other settings by name (max_depth,
    seed, wavelengths, min_power, roulette, spectral, batches, dispatch_photons, target_error,
    time_limit, target, stratified: :class:`greenflux.core.settings.TraceSettings`, whose
    defaults they take), or ``settings`` gives them as one value.

    Raises InputError for a bad scene or setting, or for a trace that does not fit in memory
    (its estimate, the memory available and what would fit named; gpu/estimate.py), and
    GLContextError without a usable context; in all cases nothing has been traced. A run
    projected, at the speed its first dispatches measure, to take longer than ``long_trace_s``
    seconds (default 5 min; None: never) warns once (gpu.estimate.LongTraceWarning) and goes
    on. ``host_memory_limit`` / ``gpu_memory_limit`` (bytes) replace the memory available, as
    the environment's GREENFLUX_HOST_MEMORY_BYTES does for the host.

    ``components``: "lamps", or a dict of component name → lamp names (e.g. ``{"direct": ["sun"],
    "diffuse": ["sky"]}``): each component is traced on its own with its share of the photons
    and ``res.components[name]`` is its result; ``res`` itself is their sum (module docstring).

    ``count_traversal``: a benchmark diagnostic; ``res.traversal`` then holds the BVH node visits
    and ray-triangle tests of all closest-hit traversals (a shader variant; no measurable cost).
    """
    settings = settings_given(settings, photons, options)
    with make_job(scene, settings, components, context, count_traversal=count_traversal, long_trace_s=long_trace_s,
                  host_memory_limit=host_memory_limit, gpu_memory_limit=gpu_memory_limit) as job:
        while not job.done:
            job.run_batch()
        return job.result()


def settings_given(settings: TraceSettings | None, photons, options: dict) -> TraceSettings:
    """``settings`` itself, or the settings ``photons`` and ``options`` (keywords) make."""
    if settings is None:
        return TraceSettings.make(photons, **options)
    if photons is not None or options:
        raise InputError("give the settings as one TraceSettings (settings=) or as keywords, not both")
    if not isinstance(settings, TraceSettings):
        raise InputError(f"settings must be a TraceSettings, got {settings!r}")
    return settings


def estimate_trace(scene: Scene, photons=None, *, device: str | None = None, **settings) -> estimate.TraceEstimate:
    """The GPU and host memory a trace of ``scene`` with these settings (as ``gf.trace`` takes
    them) needs, without tracing and without a GL context: the scene is packed and the job
    planned as a trace would (so this costs what packing costs). ``device`` (a description line,
    as ``res.device``) adds what that device needs besides: on one with a loop limit, the resume
    buffer of suspended photons (gpu/photon_resume.py, up to 16 MiB). The time is known only from
    a speed measured on the device: :meth:`TraceJob.estimate` once the first dispatches have run."""
    accumulator = TraceAccumulator(scene, TraceSettings.make(photons, **settings))
    if device is not None:
        accumulator.plan.suspend_photons_for(device)
    return accumulator.estimate()


def make_job(scene: Scene, settings: TraceSettings, components=None, context=None, **job_options):
    """The job that traces ``scene`` with ``settings``: a TraceJob, or with ``components``
    ("lamps", or component name → lamp names) a ComponentJob. ``job_options`` are TraceJob's
    keywords (count_traversal, long_trace_s, host_memory_limit, gpu_memory_limit)."""
    if components is None:
        return TraceJob(scene, settings, context, **job_options)
    return ComponentJob(scene, settings, components, context, **job_options)


@dataclass(frozen=True)
class LightComponent:
    """One part of a split trace: the scene with this component's lamps only (the same meshes
    and sensors), its settings, and its share of the emitted power."""

    scene: Scene
    settings: TraceSettings
    share: float


def split_components(scene: Scene, settings: TraceSettings, components) -> dict[str, LightComponent]:
    """Each light component's part (module docstring): photons in proportion to its share of the
    emitted power (at least MIN_PART_PHOTONS), seed ``seed + i · step`` for the i-th component,
    the time limit shared equally; a target error applies to each part (the sum's relative
    error is then at most the target). InputError where the components do not split the lamps
    or one emits nothing on the grid."""
    scene.check_traceable()
    groups = lamp_groups(scene, components)
    grid, bounds = settings.wavelengths, scene.bounds()
    power = {g: sum(float(lamp.bucket_power_w(grid, bounds).sum()) for lamp in lamps) for g, lamps in groups.items()}
    dark = [g for g, p in power.items() if not p > 0.0]
    if dark:
        raise InputError(f"light component {dark[0]!r} emits no power in {grid.start_nm:g}-{grid.end_nm:g} nm")
    total = sum(power.values())
    time_limit = None if settings.time_limit is None else settings.time_limit / len(groups)
    parts = {}
    for i, (group, lamps) in enumerate(groups.items()):
        photons = max(int(round(settings.photons * power[group] / total)), MIN_PART_PHOTONS)
        seed = (settings.seed + i * _SEED_STEP) % (MAX_SEED + 1)
        part = dataclasses.replace(settings, photons=photons, seed=seed, time_limit=time_limit)
        parts[group] = LightComponent(scene.with_lamps(lamps), part, power[group] / total)
    return parts


def lamp_groups(scene: Scene, components) -> dict[str, list]:
    """``components``: "lamps" (one per lamp, by name) or a dict name → lamp names, which must
    name every lamp of the scene once."""
    by_name = {}
    for lamp in scene.lamps:
        if lamp.name in by_name:
            raise InputError(f"components need unique lamp names: {lamp.name!r} appears twice")
        by_name[lamp.name] = lamp
    if components == "lamps":
        return {name: [lamp] for name, lamp in by_name.items()}
    if not isinstance(components, dict) or not components:
        raise InputError(f"components must be 'lamps' or a dict of name -> lamp names, got {components!r}")
    groups, used = {}, set()
    for group, names in components.items():
        names = [names] if isinstance(names, str) else list(names)
        missing = [n for n in names if n not in by_name]
        if missing:
            raise InputError(f"component {group!r}: no lamp named {', '.join(map(repr, missing))} "
                             f"(lamps: {', '.join(map(repr, by_name))})")
        twice = used.intersection(names)
        if twice:
            raise InputError(f"component {group!r}: lamp {sorted(twice)[0]!r} is already in another component")
        used.update(names)
        groups[group] = [by_name[n] for n in names]
    left = [n for n in by_name if n not in used]
    if left:
        raise InputError(f"components leave out lamp {', '.join(map(repr, left))}: every lamp must be in one")
    return groups


class ComponentJob:
    """A trace split into light components, with TraceJob's interface (``done``, ``run_batch``,
    ``progress``, ``relative_error``, ``result``, ``release``): one TraceJob per part
    (:func:`split_components`), run in turn, each made when its turn comes and freed when it
    is done, so only one part holds GPU memory. The constructor checks the split and prepares
    the first part (validated, packed, compiled). ``result()`` is the parts' sum, with
    ``components`` holding each part's result."""

    def __init__(self, scene: Scene, settings: TraceSettings, components, context=None, **job_options):
        self.settings = settings
        self.parts = split_components(scene, settings, components)
        self.ctx = context or get_context()
        self._options = job_options
        self._finished = {}  # component name -> (result, batches done, relative error)
        self._name, self._job = None, None
        self._start_next()
        self.device = self._job.device

    def _start_next(self):
        self._name = next(name for name in self.parts if name not in self._finished)
        part = self.parts[self._name]
        self._job = TraceJob(part.scene, part.settings, self.ctx, **self._options)

    @property
    def done(self) -> bool:
        return len(self._finished) == len(self.parts)

    def run_batch(self):
        """Run the next batch of the part now tracing (the next part is made when its turn comes)."""
        if self.done:
            raise RuntimeError("all batches of this trace have run")
        if self._job is None:
            self._start_next()
        job = self._job
        job.run_batch()
        if job.done:
            self._finished[self._name] = (job.result(), job.batches_done, job.relative_error())
            job.release()
            self._job = None

    def _running(self) -> list:
        return [] if self._job is None else [self._job]

    @property
    def progress(self) -> float:
        """The parts' progress weighted by their shares of the emitted power."""
        now = 0.0 if self._job is None else self.parts[self._name].share * self._job.progress
        return now + sum(self.parts[name].share for name in self._finished)

    @property
    def batches_done(self) -> int:
        """Batches every part has run (a partial result needs two in each)."""
        counts = {name: batches for name, (_, batches, _) in self._finished.items()}
        if self._job is not None:
            counts[self._name] = self._job.batches_done
        return min(counts.get(name, 0) for name in self.parts)

    @property
    def photons_done(self) -> int:
        return sum(r.photons for r, _, _ in self._finished.values()) + sum(j.photons_done for j in self._running())

    @property
    def trace_s(self) -> float:
        return sum(r.timings["trace_s"] for r, _, _ in self._finished.values()) + \
            sum(j.trace_s for j in self._running())

    def relative_error(self) -> float:
        """The largest current relative error of the parts that have one (nan before any)."""
        errors = [e for _, _, e in self._finished.values()] + [j.relative_error() for j in self._running()]
        errors = [e for e in errors if math.isfinite(e)]
        return max(errors) if errors else float("nan")

    def estimated_seconds_left(self) -> float:
        p = self.progress
        return self.trace_s * (1.0 - p) / p if p > 0.0 else float("nan")

    def result(self, partial: bool = False) -> TraceResult:
        """The parts' sum; before the last part is done only with ``partial=True``, once every
        part has run two batches (:attr:`batches_done`)."""
        if not self.done and not partial:
            raise RuntimeError("the trace has not finished: call result(partial=True) for what is done")
        if self.batches_done < 2:
            raise RuntimeError("a result needs at least two batches of every light component (standard errors)")
        results = {name: r for name, (r, _, _) in self._finished.items()}
        if self._job is not None:
            results[self._name] = self._job.result(partial=True)
        return sum_results({name: results[name] for name in self.parts})

    def release(self):
        """Free the GPU buffers of the part now tracing (finished parts have freed theirs)."""
        if self._job is not None:
            self._job.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()
