"""A trace split into light components, run batch by batch as the Blender operator needs (bpy-free).

A daylight trace is split into "direct" (the sun), "diffuse" (the sky) and "lamps" (the scene's
other lights), as ``gf.trace(..., components=...)`` does (gpu/component_trace.py): each group is
traced on its own with photons in proportion to its share of the emitted power and its own seed,
and the results are summed (core.results.result_sum), so ``result.components[name]`` holds each part and
the result itself their sum. :class:`ComponentJob` does this one batch at a time, with
:class:`~greenflux.gpu.tracer.TraceJob`'s interface, so that the modal operator can show progress
and cancel; its parts keep the scene's sensors, which the engine's own split does not carry over.
Every part is prepared (validated, packed, compiled) before the first batch runs.
"""

from __future__ import annotations

import math

from ..core.errors import InputError
from ..core.results.result_sum import sum_results
from ..core.geometry.scene import Scene
from ..core.settings import MAX_SEED, TraceSettings
from ..gpu.component_trace import lamp_groups
from ..gpu.tracer import TraceJob

_SEED_STEP = 0x9E3779B97F4A7C15  # as gpu/component_trace.py: distinct, independent streams
MIN_PART_PHOTONS = 64


def trace_job(scene: Scene, settings_kwargs: dict, components=None, context=None):
    """A TraceJob for ``scene`` with ``TraceSettings.make(**settings_kwargs)``, or a
    ComponentJob when ``components`` (component name → lamp names) are given."""
    if not components:
        return TraceJob(scene, TraceSettings.make(**settings_kwargs), context)
    return ComponentJob(scene, settings_kwargs, components, context)


def _part_scene(scene: Scene, lamps) -> Scene:
    return scene.with_lamps(lamps)


class ComponentJob:
    """One TraceJob per light component, run in turn; ``result()`` is their sum with
    ``components`` holding the parts (module docstring)."""

    def __init__(self, scene: Scene, settings_kwargs: dict, components: dict, context=None):
        scene.check_traceable()
        groups = lamp_groups(scene, components)
        settings = TraceSettings.make(**settings_kwargs)
        self.settings = settings
        grid, bounds = settings.wavelengths, scene.bounds()
        power = {g: sum(float(lamp.bucket_power_w(grid, bounds).sum()) for lamp in lamps) for g, lamps in groups.items()}
        dark = [g for g, p in power.items() if not p > 0.0]
        if dark:
            raise InputError(f"light component {dark[0]!r} emits no power in {grid.start_nm:g}-{grid.end_nm:g} nm")
        total = sum(power.values())
        self.shares = {g: p / total for g, p in power.items()}
        self.jobs = {}
        try:
            for i, (group, lamps) in enumerate(groups.items()):
                kwargs = dict(settings_kwargs, seed=(settings.seed + i * _SEED_STEP) % (MAX_SEED + 1),
                              photons=max(int(round(settings.photons * self.shares[group])), MIN_PART_PHOTONS))
                if settings.time_limit is not None:  # the run's limit, shared equally
                    kwargs["time_limit"] = settings.time_limit / len(groups)
                self.jobs[group] = TraceJob(_part_scene(scene, lamps), TraceSettings.make(**kwargs), context)
        except BaseException:
            self.release()
            raise
        first = next(iter(self.jobs.values()))
        self.ctx, self.device = first.ctx, first.device

    def _current(self):
        return next((job for job in self.jobs.values() if not job.done), None)

    @property
    def done(self) -> bool:
        return self._current() is None

    @property
    def progress(self) -> float:
        return sum(self.shares[g] * job.progress for g, job in self.jobs.items())

    @property
    def batches_done(self) -> int:
        """Batches every part has run (a partial result needs two in each)."""
        return min(job.batches_done for job in self.jobs.values())

    @property
    def photons_done(self) -> int:
        return sum(job.photons_done for job in self.jobs.values())

    @property
    def trace_s(self) -> float:
        return sum(job.trace_s for job in self.jobs.values())

    def run_batch(self):
        job = self._current()
        if job is None:
            raise RuntimeError("all batches of this trace have run")
        job.run_batch()

    def relative_error(self) -> float:
        """The largest current relative error of the parts that have one (nan before any)."""
        errors = [e for e in (job.relative_error() for job in self.jobs.values()) if math.isfinite(e)]
        return max(errors) if errors else float("nan")

    def estimated_seconds_left(self) -> float:
        p = self.progress
        return self.trace_s * (1.0 - p) / p if p > 0.0 else float("nan")

    def result(self, partial: bool = False):
        return sum_results({g: job.result(partial=partial) for g, job in self.jobs.items()})

    def release(self):
        for job in getattr(self, "jobs", {}).values():
            job.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()
