"""The GPU-free half of a trace: a batch's integer tallies in, statistics, the stop rule, progress and
the result out.

Tallies are 64-bit fixed-point integers per batch (see shaders/tally.glsl), laid out as the plan
says (gpu/trace_plan.py, gpu/contract.py). :meth:`TraceAccumulator.add_batch` checks a batch's
tallies for exact energy closure, converts them to watts in float64 and adds them to the batch
statistics. Added in batch order, they give the same result bit for bit wherever each batch was
traced: in this process (gpu/trace_job.py), in another one, or on Dask workers merged here
(gpu/batch_range.py). Nothing here needs a GL context.

A target-accuracy run plans its photon cap in equal batches (core/settings.py) and stops after the
batch at which the stopping figure's relative error reaches the target, or the time limit passes.
Its figures are those of the batches run, scaled by planned/traced photons exactly as a partial
result's, and its standard errors are the batch-means errors over those batches.
"""

from __future__ import annotations

import math
import resource
import time
import warnings

import numpy as np

from ..core.geometry.scene import Scene
from ..core.results.batch_stats import BatchStatistics, figure_relative_error
from ..core.results.result import TraceResult
from ..core.settings import TraceSettings
from . import estimate
from .contract import BINDING, LEDGER
from .ledger_closure import check_closure
from .packing import UNITS_PER_PHOTON
from .trace_plan import TracePlan

# Seconds of tracing before the speed measured within a batch projects a run's time.
SPEED_MIN_S = 0.5
CATEGORIES = len(LEDGER)


class TraceAccumulator:
    """A planned trace (:class:`~greenflux.gpu.trace_plan.TracePlan`) whose batches are added as
    raw tallies (:meth:`add_batch`), with the statistics so far, the stop rule (``done``,
    ``stop_reason``: "target", "time_limit" or "photons"), progress, estimates and the
    :meth:`result`. Whoever traces the batches fills in ``device``, ``compile_s``, ``gpu_bytes``,
    ``memory`` (GPU bytes), ``trace_s`` and ``photons_per_s`` (:meth:`note_speed`)."""

    def __init__(self, scene: Scene, settings: TraceSettings, *, count_traversal: bool = False):
        self.t_start = time.perf_counter()
        self.plan = plan = TracePlan(scene, settings, count_traversal=count_traversal)
        self.scene, self.settings = scene, settings
        self.stats = BatchStatistics(settings.photons, settings.batches, unit=plan.spectra.total_power_w)
        self._watts_per_unit = plan.spectra.total_power_w / settings.photons / UNITS_PER_PHOTON
        self.stop_reason = None
        self._figure_error = float("nan")
        self.batches_done = self.photons_done = self.segments = 0
        self.traversal = None
        self.device, self.compile_s, self.gpu_bytes, self.memory = "", 0.0, 0, {}
        self.trace_s = 0.0
        self.photons_per_s = None  # measured from the first dispatches on (note_speed)
        self.long_trace_s = None  # seconds above which a projected run warns once (None: never)
        self._long_warned = False

    @property
    def features(self) -> dict:
        """The ``#define``s of the trace shader (the plan's)."""
        return self.plan.features

    # -- adding batches -------------------------------------------------------------------------
    def add_batch(self, counts: dict[int, np.ndarray]):
        """Add the raw tallies of the next batch (number ``batches_done``): the uint64 counts per
        tally binding, as a batch tracer returned them here or in another process. Added in
        batch order, they give the same result bit for bit wherever each batch was traced."""
        if self.done:
            raise RuntimeError("all batches of this trace have run")
        batch_photons = self.plan.batch_sizes[self.batches_done]
        self._accumulate(counts, batch_photons)
        self.photons_done += batch_photons
        self.batches_done += 1
        self._figure_error = figure_relative_error(self.stats, self.settings.target, self.plan.object_index)
        self.stop_reason = self._stop_reason()

    def _stop_reason(self):
        """Why the run stops after the batch just added, or None to go on."""
        s, n = self.settings, self.batches_done
        if s.target_error is not None and n >= s.min_batches and self._figure_error <= s.target_error:
            return "target"
        if n == len(self.plan.batch_sizes):
            return "photons"
        if s.time_limit is not None and n >= 2 and self.elapsed_s >= s.time_limit:
            return "time_limit"
        return None

    def _accumulate(self, counts, batch_photons):
        plan = self.plan
        spectra, geometry, nc = plan.spectra, plan.geometry, plan.spectra.n_channels
        obj = counts[BINDING.OBJECT_TALLY].astype(np.float64).reshape(len(geometry.object_names), nc)
        face = counts[BINDING.FACE_TALLY].astype(np.float64)[: geometry.face_count * nc].reshape(-1, nc)
        ledger = counts[BINDING.LEDGER_TALLY]
        self.segments += int(ledger[-1])
        if BINDING.TRAVERSAL_TALLY in counts:
            self.traversal = self.traversal or {"node_visits": 0, "triangle_tests": 0}
            self.traversal["node_visits"] += int(counts[BINDING.TRAVERSAL_TALLY][0])
            self.traversal["triangle_tests"] += int(counts[BINDING.TRAVERSAL_TALLY][1])
        lamp_counts = ledger[CATEGORIES * nc: CATEGORIES * nc + len(self.scene.lamps)]
        if int(lamp_counts.sum()) != batch_photons:  # every photon counts itself once: none lost
            raise RuntimeError(f"a batch of {batch_photons} photons counted {int(lamp_counts.sum())}: "
                               "a dispatch did not run")
        cat = ledger[: CATEGORIES * nc].astype(np.float64).reshape(CATEGORIES, nc)
        emitted = cat[LEDGER.EMITTED] if spectra.strategy == "sampled" else spectra.emitted_units(lamp_counts)
        terms = np.stack([emitted, obj.sum(axis=0), cat[LEDGER.ESCAPED], cat[LEDGER.CUT_DEPTH], cat[LEDGER.CUT_POWER],
                          cat[LEDGER.ROULETTE_LOST] - cat[LEDGER.ROULETTE_GAIN],
                          cat[LEDGER.REWEIGHT_LOST] - cat[LEDGER.REWEIGHT_GAIN]])
        check_closure(terms, batch_photons, device=self.device, max_depth=self.settings.max_depth)
        to_buckets = spectra.channel_shape * self._watts_per_unit  # (channels, buckets) in W per unit
        ledger_w, obj_w, face_w = terms @ to_buckets, obj @ to_buckets, face @ to_buckets
        plant = plan.plant_weights  # (buckets, figures): per-batch plant figures, exact errors
        sensor = {}
        if BINDING.SENSOR_TALLY in counts:
            cells = counts[BINDING.SENSOR_TALLY].astype(np.float64).reshape(-1, nc) @ to_buckets
            whole = np.stack([cells[sl].sum(axis=0) for sl in plan.sensors.cell_slices.values()])
            sensor = {"sensor": cells, "sensor_whole": whole, "sensor_plant": cells @ plant,
                      "sensor_whole_plant": whole @ plant,
                      # over all buckets, per batch: exact errors of the totals (buckets are correlated)
                      "sensor_total": cells.sum(axis=1), "sensor_whole_total": whole.sum(axis=1)}
        self.stats.add(batch_photons, object=obj_w, object_total=obj_w.sum(axis=1), face=face_w,
                       face_total=face_w.sum(axis=1), ledger=ledger_w, ledger_total=ledger_w.sum(axis=1),
                       object_plant=obj_w @ plant, face_plant=face_w @ plant, **sensor)

    # -- progress -------------------------------------------------------------------------------
    @property
    def done(self) -> bool:
        return self.stop_reason is not None

    @property
    def elapsed_s(self) -> float:
        """Wall-clock seconds since the job was created (what ``time_limit`` is measured in)."""
        return time.perf_counter() - self.t_start

    @property
    def progress(self) -> float:
        """Fraction of the photons traced so far; for a target-accuracy run the furthest of that,
        the time used of the limit and the error's way to the target ((target/error)², as the
        error falls as 1/sqrt(N)), below 1 until the run has stopped."""
        photons = self.photons_done / self.settings.photons
        s = self.settings
        if not s.progressive or self.done:
            return 1.0 if self.done else photons
        parts = [photons]
        if s.time_limit is not None:
            parts.append(self.elapsed_s / s.time_limit)
        err = self._figure_error
        if s.target_error is not None and math.isfinite(err) and err > 0.0:
            parts.append((s.target_error / err) ** 2)
        return min(max(parts), 0.999)

    def relative_error(self) -> float:
        """Current relative standard error of the total absorbed power, or for a target-accuracy
        run of its stopping figure (nan before two batches)."""
        if self.settings.target_error is not None:
            return self._figure_error
        if self.batches_done < 2:
            return float("nan")
        i = 1  # "absorbed" in the ledger
        total = self.stats.total("ledger_total")[i]
        return float(self.stats.stderr("ledger_total")[i] / total) if total > 0 else float("nan")

    def estimated_seconds_to_target(self) -> float:
        """Trace seconds still needed for the target error, from the error falling as 1/sqrt(N):
        t_so_far · ((error/target)² − 1); 0 once it is met, nan without a target or an estimate."""
        s, err = self.settings, self._figure_error
        if s.target_error is None or math.isnan(err):
            return float("nan")
        if err <= s.target_error:
            return 0.0
        return self.trace_s * ((err / s.target_error) ** 2 - 1.0)

    def estimated_seconds_left(self) -> float:
        """Seconds until the run stops, whichever comes first: the target, the photon cap (at the
        speed so far) or the time limit; 0 when done, nan before anything is known."""
        if self.done:
            return 0.0
        s = self.settings
        left = []
        if self.photons_done:
            left.append(self.trace_s * (s.photons - self.photons_done) / self.photons_done)
        if s.time_limit is not None:
            left.append(max(s.time_limit - self.elapsed_s, 0.0))
        to_target = self.estimated_seconds_to_target()
        if not math.isnan(to_target):
            left.append(to_target)
        return min(left) if left else float("nan")

    def estimate(self) -> estimate.TraceEstimate:
        """GPU bytes (exactly the buffers a batch tracer uploads), host bytes (model) and, once
        the first dispatches have measured the speed, the projected trace seconds."""
        layout, seconds = self.plan.layout(), None
        if self.photons_per_s:
            seconds = estimate.projected_seconds(self.settings, self.photons_per_s, self.trace_s,
                                                 self.estimated_seconds_to_target())
            seconds = None if math.isnan(seconds) else seconds
        return estimate.TraceEstimate(layout.gpu(), layout.host(), self.settings.photons, self.photons_per_s, seconds)

    def note_speed(self, batch_photons: int, batch_s: float):
        """Photons per second so far (this batch's ``batch_photons`` traced in ``batch_s``
        included), once at least ``SPEED_MIN_S`` of tracing or a whole batch is behind it; then
        warn once if the run is projected to take longer than ``long_trace_s``."""
        photons, seconds = self.photons_done + batch_photons, self.trace_s + batch_s
        if photons <= 0 or seconds <= 0.0 or (batch_photons and seconds < SPEED_MIN_S):
            return
        self.photons_per_s = photons / seconds
        if self.long_trace_s is None or self._long_warned:
            return
        projected = self.estimate().seconds
        if projected is not None and projected > self.long_trace_s:
            self._long_warned = True
            warnings.warn(estimate.long_trace_message(self.settings, projected, self.photons_per_s, self.device,
                                                      self.long_trace_s), estimate.LongTraceWarning, stacklevel=3)

    # -- the result -----------------------------------------------------------------------------
    def result(self, partial: bool = False) -> TraceResult:
        """The result so far. Before the last batch only with ``partial=True``: then figures are
        scaled to the photons traced and the result says ``partial``."""
        if not self.done and not partial:
            raise RuntimeError("the trace has not finished: call result(partial=True) for what is done")
        if self.batches_done < 2:
            raise RuntimeError("a result needs at least two batches (standard errors)")
        plan, geometry, sensors = self.plan, self.plan.geometry, self.plan.sensors
        timings = {"pack_s": geometry.pack_seconds, "bvh_build_s": geometry.bvh_seconds,
                   "compile_s": self.compile_s, "trace_s": self.trace_s,
                   "total_s": time.perf_counter() - self.t_start, "gpu_bytes": self.gpu_bytes,
                   "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}
        target_met = None if self.settings.target_error is None else self.stop_reason == "target"
        return TraceResult(self.settings.wavelengths, self.settings, list(plan.object_index),
                           geometry.face_slices, self.stats, spectral_strategy=plan.spectra.strategy,
                           segments=self.segments, timings=timings, device=self.device,
                           lamp_power_w=plan.spectra.lamp_power_w,
                           blockers=[m.name for m in self.scene.tallied_objects if not m.measured],
                           photons_done=self.photons_done, partial=not self.done,
                           target_met=target_met, rel_error=self._figure_error, stop_reason=self.stop_reason,
                           memory={**self.memory, **{f"host_{k}": v for k, v in plan.layout().host().items()}},
                           features=plan.features, traversal=self.traversal,
                           sensors=None if sensors is None else (sensors.cell_slices, sensors.cell_areas_m2),
                           areas_m2=geometry.areas_m2)

    def release(self):
        """Nothing to free (no GPU side); a job with one frees its buffers here."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()
