"""Run a trace on the GPU (or llvmpipe): upload the packed scene, dispatch batches, read tallies back.

Tallies are 64-bit fixed-point integers per batch (see shaders/tally.glsl); each batch is read back,
checked for exact energy closure, converted to watts in float64 and added to the batch statistics.
``TraceJob.trace_batch`` traces any one batch and returns those raw integers; ``add_batch`` adds
them in batch order, so a run can be split across processes (gpu/batch_range.py).

A target-accuracy run plans its photon cap in equal batches (TraceSettings.make) and stops after
the batch at which the stopping figure's relative error reaches the target, or the time limit
passes. Its figures are those of the batches run, scaled by planned/traced photons exactly as a
partial result's, and its standard errors are the batch-means errors over those batches.
"""

from __future__ import annotations

import itertools
import math
import resource
import time
import warnings

import numpy as np

from ..core.results.batch_stats import BatchStatistics, figure_relative_error
from ..core.errors import InputError
from ..core.results.result import TraceResult
from ..core.results.result_plant import plant_weights
from ..core.geometry.scene import Scene
from ..core.settings import TraceSettings
from . import estimate
from .dispatch_pacing import DispatchPacer
from .context import describe, free_device_memory_bytes, get_context
from .instancing import PackedInstancedGeometry
from .packing import UNITS_PER_PHOTON, PackedGeometry, PackedSensors, SpectralTables
from .programs import program_for

# Ledger categories as laid out in shaders/tally.glsl.
ESCAPED, CUT_DEPTH, CUT_POWER, ROULETTE_LOST, ROULETTE_GAIN, REWEIGHT_LOST, REWEIGHT_GAIN, EMITTED = range(8)
CATEGORIES = 8
WORKGROUP_SIZE = 64
# Paths longer than this risk Mesa llvmpipe's per-invocation loop limit (tests/gpu/test_extremes.py).
LLVMPIPE_SAFE_DEPTH = 1000
# Seconds of tracing before the speed measured within a batch projects a run's time.
SPEED_MIN_S = 0.5


LAMP_VEC4S = 6  # vec4 per lamp record (shaders/lamps.glsl)


def _pack_lamps(scene: Scene, bounds, origin, groups) -> tuple[np.ndarray, np.ndarray]:
    """Lamp records, and the direction tables of photometric lamps and skies concatenated."""
    out = np.zeros((len(scene.lamps), LAMP_VEC4S, 4), dtype=np.float32)
    tables, offset = [], 0
    for i, lamp in enumerate(scene.lamps):
        kind, position, axis, u, v, (a, b) = lamp.emitter(bounds)
        out[i, 0, :3], out[i, 0, 3] = np.asarray(position) - origin, kind
        out[i, 1, :3], out[i, 1, 3] = axis, a
        out[i, 2, :3], out[i, 2, 3] = u, b
        out[i, 3, :3] = v
        header = [groups[i], 0, 0, 0]
        table = lamp.direction_table(bounds)
        if table is not None:
            data = table.packed()
            header = [groups[i], offset, *table.shape]
            tables.append(data)
            offset += len(data)
        out[i, 3, 3] = np.array([header[0]], dtype=np.int32).view(np.float32)[0]
        out[i, 4, :3] = np.array(header[1:], dtype=np.int32).view(np.float32)
        out[i, 5, :3] = lamp.half_extents(bounds)
    table_data = np.concatenate(tables) if tables else np.zeros(1, dtype=np.float32)
    return out, table_data


def _defines(scene, geometry, spectra, settings, sensors=None) -> dict:
    kinds = {lamp.kind for lamp in scene.lamps}
    soft = any(getattr(lamp, "soft_edge", 0.0) > 0.0 for lamp in scene.lamps)
    return {
        "WORKGROUP_SIZE": WORKGROUP_SIZE,
        "N_CHANNELS": spectra.n_channels,
        "N_LAMPS": len(scene.lamps),
        "SPECTRAL_FULL": spectra.strategy == "full",
        "SPECTRAL_SAMPLED": spectra.strategy == "sampled",
        "HAS_TRANSMISSION": spectra.has_transmission,
        "HAS_FACE_TALLY": geometry.face_count > 0,
        "USE_ROULETTE": settings.roulette > 0.0,
        "USE_MIN_POWER": settings.min_power > 0.0,
        "STRATIFIED": settings.stratified,
        "HAS_POINT": 0 in kinds, "HAS_SPOT": 1 in kinds, "HAS_SUN": 2 in kinds,
        "HAS_RECT": 3 in kinds, "HAS_DISC": 4 in kinds, "HAS_PHOTOMETRIC": 5 in kinds, "HAS_SKY": 6 in kinds,
        "HAS_SOFT_SPOT": soft,
        "STACK_SIZE": max(8, geometry.bvh_depth + 2),
        "HAS_INSTANCES": bool(scene.instances),
        **({"TOP_STACK_SIZE": max(8, geometry.top_depth + 2)} if scene.instances else {}),
        "HAS_SENSORS": bool(scene.sensors),
        **{k: v for k, v in spectra.material_features.items() if k != "HAS_TRANSMISSION"},
    } | ({} if sensors is None else {"SENSOR_TRI_BASE": sensors.triangle_base,
                                     "SENSOR_STACK_SIZE": max(8, sensors.bvh_depth + 2)})


def _read_u64(buffer, count: int) -> np.ndarray:
    words = np.frombuffer(buffer.read(size=8 * count), dtype=np.uint32).reshape(-1, 2)
    return words[:, 0].astype(np.uint64) | (words[:, 1].astype(np.uint64) << np.uint64(32))


def trace(scene: Scene, photons=None, max_depth=10, seed=1, wavelengths=(300, 800, 5), *,
          min_power=0.0, roulette=0.0, spectral="auto", batches=16, dispatch_photons=1 << 18,
          target_error=None, time_limit=None, target="objects", stratified=True, components=None,
          context=None, count_traversal=False, long_trace_s=estimate.LONG_TRACE_S, host_memory_limit=None,
          gpu_memory_limit=None) -> TraceResult:
    """Trace ``photons`` photons (default 10^6) through ``scene``; with ``target_error`` (e.g.
    0.01) and/or ``time_limit`` (s) trace until the ``target`` figure's relative standard error
    is at most ``target_error``, the time is up, or ``photons`` (then an upper bound, default
    10^9) are traced: ``res.target_met``, ``res.rel_error``, ``res.photons`` and
    ``res.stop_reason`` say how it ended. See :class:`greenflux.core.settings.TraceSettings`.

    Raises InputError for a bad scene or setting, or for a trace that does not fit in memory
    (its estimate, the memory available and what would fit named; gpu/estimate.py), and
    GLContextError without a usable context; in all cases nothing has been traced. A run
    projected, at the speed its first dispatches measure, to take longer than ``long_trace_s``
    seconds (default 5 min; None: never) warns once (gpu.estimate.LongTraceWarning) and goes
    on. ``host_memory_limit`` / ``gpu_memory_limit`` (bytes) replace the memory available, as
    the environment's GREENFLUX_HOST_MEMORY_BYTES does for the host.

    ``components``: "lamps", or a dict of component name → lamp names (e.g. ``{"direct": ["sun"],
    "diffuse": ["sky"]}``): each component is traced on its own and ``res.components[name]`` is
    its result; ``res`` itself is their sum (see gpu/component_trace.py).

    ``count_traversal``: a benchmark diagnostic; ``res.traversal`` then holds the BVH node visits
    and ray-triangle tests of all closest-hit traversals (a shader variant; no measurable cost).
    """
    if components is not None:
        from .component_trace import trace_components
        return trace_components(scene, components, trace, photons=photons, seed=seed, wavelengths=wavelengths,
                                max_depth=max_depth, min_power=min_power, roulette=roulette, spectral=spectral,
                                batches=batches, dispatch_photons=dispatch_photons, target_error=target_error,
                                time_limit=time_limit, target=target, stratified=stratified, context=context,
                                long_trace_s=long_trace_s, host_memory_limit=host_memory_limit,
                                gpu_memory_limit=gpu_memory_limit)
    settings = TraceSettings.make(photons, max_depth, seed, wavelengths, min_power, roulette, spectral,
                                  batches, dispatch_photons, target_error=target_error,
                                  time_limit=time_limit, target=target, stratified=stratified)
    with TraceJob(scene, settings, context, count_traversal=count_traversal, long_trace_s=long_trace_s,
                  host_memory_limit=host_memory_limit, gpu_memory_limit=gpu_memory_limit) as job:
        while not job.done:
            job.run_batch()
        return job.result()


class TraceJob:
    """A trace prepared on the GPU and run one statistical batch at a time, so that a caller (the
    Blender operator, a progress bar) can report progress, show the current error and cancel.

    Validation, packing, the memory check (gpu/estimate.py) and compilation happen in the
    constructor: a job that exists can run. ``done`` turns true after the last planned batch, or
    for a target-accuracy run as soon as it has stopped (``stop_reason``: "target", "time_limit"
    or "photons"). :meth:`estimate` gives its memory and, once measured, its time.
    """

    def __init__(self, scene: Scene, settings: TraceSettings, context=None, *, count_traversal=False,
                 long_trace_s=estimate.LONG_TRACE_S, host_memory_limit=None, gpu_memory_limit=None):
        self._plan(scene, settings)
        if count_traversal:  # node visits and triangle tests (binding 15), a benchmark diagnostic
            self.features["COUNT_TRAVERSAL"] = 1
            self._tally_sizes[15] = 2
        self.long_trace_s = None if long_trace_s is None else float(long_trace_s)
        self.ctx = context or get_context()
        with self.ctx:  # make it current: another context (Blender's, OSMesa) may be current here
            self.device = describe(self.ctx)  # moderngl caches ctx.info on first read: read it while current
            gpu_free = gpu_memory_limit if gpu_memory_limit is not None else free_device_memory_bytes(self.ctx)
        estimate.check_memory(self.estimate(), self.device, host_limit=host_memory_limit, gpu_free=gpu_free,
                              gpu_source="the given gpu_memory_limit" if gpu_memory_limit is not None
                              else "reports", fits=estimate.what_fits(self._layout(), self.device,
                                                                      host_memory_limit, gpu_free))
        if "llvmpipe" in self.device and settings.max_depth > LLVMPIPE_SAFE_DEPTH:
            warnings.warn(f"max_depth {settings.max_depth} on llvmpipe: Mesa ends a shader invocation's loops "
                          "after 65 535 iterations in all (about 2000-3000 ray segments), so very long photon "
                          "paths may be cut; the energy-ledger check refuses most such traces, but some can "
                          "count as escaped. Use Russian roulette or a max_depth up to "
                          f"{LLVMPIPE_SAFE_DEPTH} on this device.", RuntimeWarning, stacklevel=3)
        with self.ctx:
            self._upload()

    @classmethod
    def merger(cls, scene: Scene, settings: TraceSettings) -> "TraceJob":
        """A job that traces nothing and needs no GL context: it adds raw batch tallies traced
        elsewhere (:meth:`add_batch`, in batch order) and gives their :meth:`result`, the same bit
        for bit as the job that traced them all (gpu/batch_range.py). ``device``, ``compile_s``,
        ``trace_s`` and ``memory`` are for the caller to fill in from the tracing processes."""
        job = cls.__new__(cls)
        job._plan(scene, settings)
        job.ctx, job.device, job.compile_s, job.gpu_bytes, job.memory = None, "", 0.0, 0, {}
        job.long_trace_s = None
        return job

    # -- set-up ---------------------------------------------------------------------------------
    def _plan(self, scene: Scene, settings: TraceSettings):
        """Everything but the GPU: validation, packing, the tally layout and the statistics."""
        scene.check_traceable()
        self.t_start = time.perf_counter()
        self.scene, self.settings = scene, settings
        # Result rows: measured objects in scene order (blockers share one row after them).
        self._object_index = {m.name: i for i, m in enumerate(m for m in scene.tallied_objects if m.measured)}
        _check_target(scene, settings, self._object_index)
        self.stop_reason = None
        self._figure_error = float("nan")
        self.geometry = geometry = PackedInstancedGeometry(scene) if scene.instances else PackedGeometry(scene)
        self.sensors = PackedSensors(scene, geometry.origin) if scene.sensors else None
        self.spectra = spectra = SpectralTables(scene, settings.wavelengths, settings.spectral, geometry.bounds,
                                                geometry.materials)
        self._sizes = settings.batch_sizes()
        # Each batch's first global photon index: a batch traces the same photons in any process.
        self._first_photon = list(itertools.accumulate(self._sizes[:-1], initial=0))
        self.batches_done = 0
        self.photons_done = 0
        self.segments = 0
        self.traversal = None
        self.trace_s = 0.0
        self._buffers = []
        self.pacer = DispatchPacer(settings.dispatch_photons, WORKGROUP_SIZE)
        self.features = _defines(scene, geometry, spectra, settings, self.sensors)
        nc, nobj = spectra.n_channels, len(geometry.object_names)
        self._ledger_slots = CATEGORIES * nc + len(scene.lamps) + 1
        self._tally_sizes = {7: nobj * nc, 8: max(1, geometry.face_count * nc), 9: self._ledger_slots}
        if self.sensors is not None:
            self._tally_sizes[13] = self.sensors.cell_count * nc
        self.stats = BatchStatistics(settings.photons, settings.batches, unit=spectra.total_power_w)
        self._plant_weights = plant_weights(settings.wavelengths)
        self._watts_per_unit = spectra.total_power_w / settings.photons / UNITS_PER_PHOTON
        self._input_arrays = self._packed_inputs()
        self.photons_per_s = None  # measured from the first dispatches on (see _note_speed)
        self._long_warned = False

    def _packed_inputs(self) -> dict[int, np.ndarray]:
        """The input buffers' contents by binding (shaders/trace.comp), as uploaded."""
        scene, geometry, spectra = self.scene, self.geometry, self.spectra
        lamps, table_data = _pack_lamps(scene, geometry.bounds, geometry.origin, spectra.lamp_group)
        inputs = {
            0: geometry.nodes, 1: geometry.triangles, 2: np.asarray(geometry.tri_info, dtype=np.uint32),
            3: geometry.tri_material, 4: lamps, 5: spectra.lamp_cdf, 6: spectra.optics_buffer,
            11: table_data,
        }
        if self.sensors is not None:
            inputs[12] = self.sensors.data
        if scene.instances:
            inputs[14] = geometry.instances
        if spectra.strategy == "full":
            inputs[10] = spectra.lamp_units
        elif spectra.strategy == "sampled":
            inputs[10] = spectra.channel_cdf
        return {b: np.ascontiguousarray(a) for b, a in inputs.items()}

    # -- estimates ------------------------------------------------------------------------------
    def _layout(self) -> estimate.TraceLayout:
        """The sizes this job's memory follows (gpu/estimate.py)."""
        sensors = self.sensors
        return estimate.TraceLayout(
            object_rows=len(self.geometry.object_names), face_rows=self.geometry.face_count,
            cell_rows=sensors.cell_count if sensors is not None else 0, sensors=len(self.scene.sensors),
            grid=self.settings.wavelengths, channels=self.spectra.n_channels,
            channel_per_bucket=self.spectra.strategy != "grey", plant_figures=self._plant_weights.shape[1],
            tally_slots=dict(self._tally_sizes), input_bytes={b: a.nbytes for b, a in self._input_arrays.items()},
            triangles=self.geometry.triangle_count,
            per_face=tuple((m.face_result_count, m.name) for m in [*self.scene.meshes, *self.scene.instances]
                           if m.per_face))

    def estimate(self) -> estimate.TraceEstimate:
        """GPU bytes (exactly the buffers this job uploads), host bytes (model) and, once the
        first dispatches have measured the speed, the projected trace seconds."""
        layout, seconds = self._layout(), None
        if self.photons_per_s:
            seconds = estimate.projected_seconds(self.settings, self.photons_per_s, self.trace_s,
                                                 self.estimated_seconds_to_target())
            seconds = None if math.isnan(seconds) else seconds
        return estimate.TraceEstimate(layout.gpu(), layout.host(), self.settings.photons, self.photons_per_s, seconds)

    def _upload(self):
        geometry, spectra, settings, ctx = self.geometry, self.spectra, self.settings, self.ctx
        t_compile = time.perf_counter()
        self.program = program_for(ctx, "trace.comp", self.features)
        self.compile_s = time.perf_counter() - t_compile
        self._inputs = {b: ctx.buffer(a) for b, a in self._input_arrays.items()}
        self._tallies = {b: ctx.buffer(reserve=8 * n) for b, n in self._tally_sizes.items()}
        self._buffers = list(self._inputs.values()) + list(self._tallies.values())
        self.gpu_bytes = sum(b.size for b in self._buffers)
        # What was made, by the estimate's own accounting (tests compare the two).
        self.memory = estimate.gpu_memory({b: buf.size for b, buf in self._inputs.items()},
                                          {b: buf.size for b, buf in self._tallies.items()})
        program = self.program
        program["u_max_depth"] = settings.max_depth
        program["u_ray_offset"] = geometry.ray_offset_m
        if "u_optics_params_base" in program:
            program["u_optics_params_base"] = spectra.optics_base
        for name, value in (("u_min_power", settings.min_power), ("u_roulette", settings.roulette)):
            if name in program:
                program[name] = value
        program["u_seed_lo"], program["u_seed_hi"] = settings.seed & 0xFFFFFFFF, settings.seed >> 32

    # -- running --------------------------------------------------------------------------------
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

    def run_batch(self):
        """Trace the next batch, read its tallies back and add them to the statistics; the speed
        measured on the way projects the run's time (:meth:`estimate`, LongTraceWarning)."""
        if self.done:
            raise RuntimeError("all batches of this trace have run")
        t0 = time.perf_counter()
        self.add_batch(self.trace_batch(self.batches_done, _progress=self._note_speed))
        self.trace_s += time.perf_counter() - t0
        self._note_speed(0, 0.0)

    def _note_speed(self, batch_photons: int, batch_s: float):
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

    def trace_batch(self, batch: int, *, _progress=None) -> dict[int, np.ndarray]:
        """Trace batch ``batch`` (0-based) of the planned run and return its raw tallies: the
        uint64 counts per tally binding (7 objects, 8 faces, 9 ledger, 13 sensor cells), before
        any conversion to watts. Any batch, in any order, in any process with the same scene and
        settings traces the same photons: its first global photon index and its Sobol' scramble
        key depend on the batch index only. Nothing is added to this job's statistics."""
        if self.ctx is None:
            raise RuntimeError("a merging job (TraceJob.merger) traces nothing")
        if not 0 <= batch < len(self._sizes):
            raise IndexError(f"batch {batch} is outside the run's {len(self._sizes)} batches")
        batch_photons = self._sizes[batch]
        with self.ctx:
            for binding, buf in {**self._inputs, **self._tallies}.items():
                buf.bind_to_storage_buffer(binding)
            for buf in self._tallies.values():
                buf.clear()
            if self.settings.stratified:  # a new Owen scramble of the Sobol' points per batch
                self.program["u_scramble"] = _scramble_key(self.settings.seed, batch)
            done, t_batch = 0, time.perf_counter()
            while done < batch_photons:
                n = self.pacer.next(batch_photons - done)
                start = self._first_photon[batch] + done
                if self.settings.stratified:
                    self.program["u_batch_offset"] = done
                self.program["u_photons"] = n
                self.program["u_first_lo"], self.program["u_first_hi"] = start & 0xFFFFFFFF, start >> 32
                t_dispatch = time.perf_counter()
                self.program.run(group_x=(n + WORKGROUP_SIZE - 1) // WORKGROUP_SIZE)
                if self.pacer.timing:  # to the dispatch's end: its time sizes the next (gpu/dispatch_pacing.py)
                    self.ctx.finish()
                    self.pacer.record(n, time.perf_counter() - t_dispatch)
                    if _progress is not None:  # finished dispatches: the speed so far is real
                        _progress(done + n, time.perf_counter() - t_batch)
                done += n
            error = self.ctx.error
            if error != "GL_NO_ERROR":  # a failed dispatch traces nothing: never return its tallies
                raise RuntimeError(f"a dispatch of batch {batch} failed on {self.device}: {error}")
            return {b: _read_u64(self._tallies[b], n) for b, n in self._tally_sizes.items()}

    def add_batch(self, counts: dict[int, np.ndarray]):
        """Add the raw tallies of the next batch (number ``batches_done``), as :meth:`trace_batch`
        returned them here or in another process, to the statistics. Added in batch order, they
        give the same result bit for bit wherever each batch was traced."""
        if self.done:
            raise RuntimeError("all batches of this trace have run")
        batch_photons = self._sizes[self.batches_done]
        self._accumulate(counts, batch_photons)
        self.photons_done += batch_photons
        self.batches_done += 1
        self._figure_error = figure_relative_error(self.stats, self.settings.target, self._object_index)
        self.stop_reason = self._stop_reason()

    def _stop_reason(self):
        """Why the run stops after the batch just traced, or None to go on."""
        s, n = self.settings, self.batches_done
        if s.target_error is not None and n >= s.min_batches and self._figure_error <= s.target_error:
            return "target"
        if n == len(self._sizes):
            return "photons"
        if s.time_limit is not None and n >= 2 and self.elapsed_s >= s.time_limit:
            return "time_limit"
        return None

    def _accumulate(self, counts, batch_photons):
        spectra, nc, nobj = self.spectra, self.spectra.n_channels, len(self.geometry.object_names)
        obj = counts[7].astype(np.float64).reshape(nobj, nc)
        face = counts[8].astype(np.float64)[: self.geometry.face_count * nc].reshape(-1, nc)
        ledger = counts[9]
        self.segments += int(ledger[-1])
        if 15 in counts:
            self.traversal = self.traversal or {"node_visits": 0, "triangle_tests": 0}
            self.traversal["node_visits"] += int(counts[15][0])
            self.traversal["triangle_tests"] += int(counts[15][1])
        lamp_counts = ledger[CATEGORIES * nc: CATEGORIES * nc + len(self.scene.lamps)]
        if int(lamp_counts.sum()) != batch_photons:  # every photon counts itself once: none lost
            raise RuntimeError(f"a batch of {batch_photons} photons counted {int(lamp_counts.sum())}: "
                               "a dispatch did not run")
        cat = ledger[: CATEGORIES * nc].astype(np.float64).reshape(CATEGORIES, nc)
        emitted = cat[EMITTED] if spectra.strategy == "sampled" else spectra.emitted_units(lamp_counts)
        terms = np.stack([emitted, obj.sum(axis=0), cat[ESCAPED], cat[CUT_DEPTH], cat[CUT_POWER],
                          cat[ROULETTE_LOST] - cat[ROULETTE_GAIN], cat[REWEIGHT_LOST] - cat[REWEIGHT_GAIN]])
        _check_closure(terms, batch_photons, device=self.device, max_depth=self.settings.max_depth)
        to_buckets = spectra.channel_shape * self._watts_per_unit  # (channels, buckets) in W per unit
        ledger_w, obj_w, face_w = terms @ to_buckets, obj @ to_buckets, face @ to_buckets
        plant = self._plant_weights  # (buckets, figures): per-batch plant figures, exact errors
        sensor = {}
        if 13 in counts:
            cells = counts[13].astype(np.float64).reshape(-1, nc) @ to_buckets
            whole = np.stack([cells[sl].sum(axis=0) for sl in self.sensors.cell_slices.values()])
            sensor = {"sensor": cells, "sensor_whole": whole, "sensor_plant": cells @ plant,
                      "sensor_whole_plant": whole @ plant}
        self.stats.add(batch_photons, object=obj_w, object_total=obj_w.sum(axis=1), face=face_w,
                       face_total=face_w.sum(axis=1), ledger=ledger_w, ledger_total=ledger_w.sum(axis=1),
                       object_plant=obj_w @ plant, face_plant=face_w @ plant, **sensor)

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

    def result(self, partial: bool = False) -> TraceResult:
        """The result so far. Before the last batch only with ``partial=True``: then figures are
        scaled to the photons traced and the result says ``partial``."""
        if not self.done and not partial:
            raise RuntimeError("the trace has not finished: call result(partial=True) for what is done")
        if self.batches_done < 2:
            raise RuntimeError("a result needs at least two batches (standard errors)")
        timings = {"pack_s": self.geometry.pack_seconds, "bvh_build_s": self.geometry.bvh_seconds,
                   "compile_s": self.compile_s, "trace_s": self.trace_s,
                   "total_s": time.perf_counter() - self.t_start, "gpu_bytes": self.gpu_bytes,
                   "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}
        target_met = None if self.settings.target_error is None else self.stop_reason == "target"
        return TraceResult(self.settings.wavelengths, self.settings, list(self._object_index),
                           self.geometry.face_slices, self.stats, spectral_strategy=self.spectra.strategy,
                           segments=self.segments, timings=timings, device=self.device,
                           lamp_power_w=self.spectra.lamp_power_w,
                           blockers=[m.name for m in self.scene.tallied_objects if not m.measured],
                           photons_done=self.photons_done, partial=not self.done,
                           target_met=target_met, rel_error=self._figure_error, stop_reason=self.stop_reason,
                           memory={**self.memory, **{f"host_{k}": v for k, v in self._layout().host().items()}},
                           features=self.features, traversal=self.traversal,
                           sensors=None if self.sensors is None else
                           (self.sensors.cell_slices, self.sensors.cell_areas_m2),
                           areas_m2=self.geometry.areas_m2)

    def release(self):
        """Free the GPU buffers (the compiled program stays cached on the context)."""
        if self._buffers:
            with self.ctx:
                for buf in self._buffers:
                    buf.release()
            self._buffers = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()


def _check_target(scene: Scene, settings: TraceSettings, object_index: dict):
    """A stopping figure must exist in the scene (InputError naming what is missing)."""
    target = settings.target
    if target == "faces95" and not any(m.per_face for m in scene.tallied_objects):
        raise InputError("target 'faces95' needs per-face tallies: no object is measured per face")
    if target == "sensors" and not scene.sensors:
        raise InputError("target 'sensors' needs sensors: the scene has none (scene.add_sensor)")
    if isinstance(target, tuple):
        missing = [name for name in target if name not in object_index]
        if missing:
            raise InputError(f"target: no object named {', '.join(map(repr, missing))} in the scene")


def _scramble_key(seed: int, batch: int) -> tuple[int, int]:
    """Two 32-bit keys from (seed, batch) by SplitMix64 (Steele, Lea & Flood 2014)."""
    z = (seed * 0x9E3779B97F4A7C15 + batch * 0xD1B54A32D192ED03 + 0x632BE59BD9B4E019) % 2**64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) % 2**64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) % 2**64
    z ^= z >> 31
    return z & 0xFFFFFFFF, z >> 32


def _check_closure(terms: np.ndarray, batch_photons: int, *, device: str = "", max_depth: int | None = None):
    """Emitted units must equal the sum of the other terms exactly (up to float64 rounding);
    otherwise a RuntimeError says what can have opened the ledger and what helps."""
    emitted = terms[0]
    shortfall = emitted - terms[1:].sum(axis=0)
    residual = np.abs(shortfall)
    scale = max(float(emitted.sum()), 1.0)
    if float(residual.max(initial=0.0)) > 1e-12 * scale + 64.0:
        raise RuntimeError(f"energy ledger of a batch of {batch_photons} photons does not close "
                           f"(residual {residual.max():.6g} of {scale:.6g} units): "
                           + _open_ledger_cause(float(shortfall.max(initial=0.0)), scale, device, max_depth))


def _open_ledger_cause(shortfall: float, emitted: float, device: str, max_depth) -> str:
    """Why a batch's tallies do not add up to what it emitted, and what helps. A photon stopped
    mid-path takes what it carried with it: a shortfall of at most the emitted power. A 64-bit
    tally that wrapped loses 2^64 units, more than a batch emits (at most 2^58, core/settings.py)."""
    depth = f"max_depth {max_depth}" if max_depth is not None else "max_depth"
    shorten = "Russian roulette (roulette=0.01, say) or a min_power cut, so that paths end sooner"
    if shortfall > emitted:
        return ("a 64-bit tally overflowed (the shortfall exceeds all the power the batch emitted): "
                "raise batches, so that each batch traces fewer photons")
    if shortfall <= 0.0:
        return (f"the tallies exceed the power emitted: {device or 'the device that traced it'} "
                "computed wrongly; trace on another device or driver")
    if "llvmpipe" in device:
        return (f"photons were cut off mid-path. {device.split(' | ')[0]}, Mesa's software renderer, ends a "
                "shader invocation after 65 535 loop iterations in all (BVH traversal steps and bounces "
                f"together: about 2000-3000 ray segments), and paths of up to {depth} interactions "
                f"ran longer. What helps: a max_depth up to {LLVMPIPE_SAFE_DEPTH}, {shorten}, or a "
                "hardware GPU, which has no such limit")
    return (f"photons were lost mid-path on {device or 'the device that traced it'}: its driver ended "
            f"shader invocations before their paths were done (a loop or time limit). What helps: a "
            f"lower max_depth (now {max_depth if max_depth is not None else '?'}), or {shorten}")
