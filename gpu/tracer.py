"""Run a trace on the GPU (or llvmpipe): upload the packed scene, dispatch batches, read tallies back.

Tallies are 64-bit fixed-point integers per batch (see shaders/tally.glsl); each batch is read back,
checked for exact energy closure, converted to watts in float64 and added to the batch statistics.
"""

from __future__ import annotations

import resource
import time

import numpy as np

from ..core.batch_stats import BatchStatistics
from ..core.result import LEDGER_TERMS, TraceResult
from ..core.scene import Scene
from ..core.settings import TraceSettings
from .context import describe, get_context
from .packing import UNITS_PER_PHOTON, PackedGeometry, SpectralTables
from .programs import program_for

# Ledger categories as laid out in shaders/tally.glsl.
ESCAPED, CUT_DEPTH, CUT_POWER, ROULETTE_LOST, ROULETTE_GAIN, REWEIGHT_LOST, REWEIGHT_GAIN, EMITTED = range(8)
CATEGORIES = 8
WORKGROUP_SIZE = 64


def _pack_lamps(scene: Scene, bounds, origin, groups) -> np.ndarray:
    out = np.zeros((len(scene.lamps), 4, 4), dtype=np.float32)
    for i, lamp in enumerate(scene.lamps):
        kind, position, axis, u, v, (a, b) = lamp.emitter(bounds)
        out[i, 0, :3], out[i, 0, 3] = np.asarray(position) - origin, kind
        out[i, 1, :3], out[i, 1, 3] = axis, a
        out[i, 2, :3], out[i, 2, 3] = u, b
        out[i, 3, :3] = v
        out[i, 3, 3] = np.array([groups[i]], dtype=np.int32).view(np.float32)[0]
    return out


def _defines(scene, geometry, spectra, settings) -> dict:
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
        "HAS_POINT": 0 in kinds, "HAS_SPOT": 1 in kinds, "HAS_SUN": 2 in kinds,
        "HAS_RECT": 3 in kinds, "HAS_DISC": 4 in kinds, "HAS_SOFT_SPOT": soft,
        "STACK_SIZE": max(8, geometry.bvh_depth + 2),
    }


def _read_u64(buffer, count: int) -> np.ndarray:
    words = np.frombuffer(buffer.read(size=8 * count), dtype=np.uint32).reshape(-1, 2)
    return words[:, 0].astype(np.uint64) | (words[:, 1].astype(np.uint64) << np.uint64(32))


def trace(scene: Scene, photons=10**6, max_depth=10, seed=1, wavelengths=(300, 800, 5), *,
          min_power=0.0, roulette=0.0, spectral="auto", batches=16, dispatch_photons=1 << 18,
          context=None) -> TraceResult:
    """Trace ``photons`` photons through ``scene``; see :class:`greenflux.core.settings.TraceSettings`.

    Raises InputError for a bad scene or setting and GLContextError without a usable context; in
    both cases nothing has been traced.
    """
    settings = TraceSettings.make(photons, max_depth, seed, wavelengths, min_power, roulette, spectral,
                                  batches, dispatch_photons)
    with TraceJob(scene, settings, context) as job:
        while not job.done:
            job.run_batch()
        return job.result()


class TraceJob:
    """A trace prepared on the GPU and run one statistical batch at a time, so that a caller (the
    Blender operator, a progress bar) can report progress, show the current error and cancel.

    Validation, packing and compilation happen in the constructor: a job that exists can run.
    """

    def __init__(self, scene: Scene, settings: TraceSettings, context=None):
        scene.check_traceable()
        self.t_start = time.perf_counter()
        self.scene, self.settings = scene, settings
        self.geometry = PackedGeometry(scene)
        self.spectra = SpectralTables(scene, settings.wavelengths, settings.spectral, self.geometry.bounds,
                                      self.geometry.materials)
        self.ctx = context or get_context()
        self._sizes = settings.batch_sizes()
        self.batches_done = 0
        self.photons_done = 0
        self.segments = 0
        self.trace_s = 0.0
        self._buffers = []
        with self.ctx:  # make it current: another context (Blender's, OSMesa) may be current here
            self.device = describe(self.ctx)  # moderngl caches ctx.info on first read: read it while current
            self._upload()

    # -- set-up ---------------------------------------------------------------------------------
    def _upload(self):
        scene, geometry, spectra, settings, ctx = self.scene, self.geometry, self.spectra, self.settings, self.ctx
        t_compile = time.perf_counter()
        self.program = program_for(ctx, "trace.comp", _defines(scene, geometry, spectra, settings))
        self.compile_s = time.perf_counter() - t_compile
        nc, nobj = spectra.n_channels, len(scene.meshes)
        lamps = _pack_lamps(scene, geometry.bounds, geometry.origin, spectra.lamp_group)
        inputs = {
            0: geometry.nodes, 1: geometry.triangles, 2: geometry.tri_info.astype(np.uint32),
            3: geometry.tri_material, 4: lamps, 5: spectra.lamp_cdf, 6: spectra.optics.astype(np.float32),
        }
        if spectra.strategy == "full":
            inputs[10] = spectra.lamp_units
        elif spectra.strategy == "sampled":
            inputs[10] = spectra.channel_cdf
        self._inputs = {b: ctx.buffer(np.ascontiguousarray(a).tobytes()) for b, a in inputs.items()}
        self._ledger_slots = CATEGORIES * nc + len(scene.lamps) + 1
        self._tally_sizes = {7: nobj * nc, 8: max(1, geometry.face_count * nc), 9: self._ledger_slots}
        self._tallies = {b: ctx.buffer(reserve=8 * n) for b, n in self._tally_sizes.items()}
        self._buffers = list(self._inputs.values()) + list(self._tallies.values())
        self.gpu_bytes = sum(b.size for b in self._buffers)
        program = self.program
        program["u_max_depth"] = settings.max_depth
        program["u_ray_offset"] = geometry.ray_offset_m
        for name, value in (("u_min_power", settings.min_power), ("u_roulette", settings.roulette)):
            if name in program:
                program[name] = value
        program["u_seed_lo"], program["u_seed_hi"] = settings.seed & 0xFFFFFFFF, settings.seed >> 32
        self.stats = BatchStatistics(settings.photons, settings.batches)
        self._watts_per_unit = spectra.total_power_w / settings.photons / UNITS_PER_PHOTON

    # -- running --------------------------------------------------------------------------------
    @property
    def done(self) -> bool:
        return self.batches_done == len(self._sizes)

    @property
    def progress(self) -> float:
        """Fraction of the photons traced so far."""
        return self.photons_done / self.settings.photons

    def run_batch(self):
        """Trace the next batch, read its tallies back and add them to the statistics."""
        if self.done:
            raise RuntimeError("all batches of this trace have run")
        batch_photons = self._sizes[self.batches_done]
        t0 = time.perf_counter()
        with self.ctx:
            for binding, buf in {**self._inputs, **self._tallies}.items():
                buf.bind_to_storage_buffer(binding)
            for buf in self._tallies.values():
                buf.clear()
            done = 0
            while done < batch_photons:
                n = min(self.settings.dispatch_photons, batch_photons - done)
                start = self.photons_done + done
                self.program["u_photons"] = n
                self.program["u_first_lo"], self.program["u_first_hi"] = start & 0xFFFFFFFF, start >> 32
                self.program.run(group_x=(n + WORKGROUP_SIZE - 1) // WORKGROUP_SIZE)
                done += n
            counts = {b: _read_u64(self._tallies[b], n) for b, n in self._tally_sizes.items()}
        self._accumulate(counts, batch_photons)
        self.photons_done += batch_photons
        self.batches_done += 1
        self.trace_s += time.perf_counter() - t0

    def _accumulate(self, counts, batch_photons):
        spectra, nc, nobj = self.spectra, self.spectra.n_channels, len(self.scene.meshes)
        obj = counts[7].astype(np.float64).reshape(nobj, nc)
        face = counts[8].astype(np.float64)[: self.geometry.face_count * nc].reshape(-1, nc)
        ledger = counts[9]
        self.segments += int(ledger[-1])
        lamp_counts = ledger[CATEGORIES * nc: CATEGORIES * nc + len(self.scene.lamps)]
        cat = ledger[: CATEGORIES * nc].astype(np.float64).reshape(CATEGORIES, nc)
        emitted = cat[EMITTED] if spectra.strategy == "sampled" else spectra.emitted_units(lamp_counts)
        terms = np.stack([emitted, obj.sum(axis=0), cat[ESCAPED], cat[CUT_DEPTH], cat[CUT_POWER],
                          cat[ROULETTE_LOST] - cat[ROULETTE_GAIN], cat[REWEIGHT_LOST] - cat[REWEIGHT_GAIN]])
        _check_closure(terms, batch_photons)
        to_buckets = spectra.channel_shape * self._watts_per_unit  # (channels, buckets) in W per unit
        ledger_w, obj_w, face_w = terms @ to_buckets, obj @ to_buckets, face @ to_buckets
        self.stats.add(batch_photons, object=obj_w, object_total=obj_w.sum(axis=1), face=face_w,
                       face_total=face_w.sum(axis=1), ledger=ledger_w, ledger_total=ledger_w.sum(axis=1))

    def relative_error(self) -> float:
        """Current relative standard error of the total absorbed power (nan before two batches)."""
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
        return TraceResult(self.settings.wavelengths, self.settings, [m.name for m in self.scene.meshes],
                           self.geometry.face_slices, self.stats, spectral_strategy=self.spectra.strategy,
                           segments=self.segments, timings=timings, device=self.device,
                           lamp_power_w=self.spectra.lamp_power_w,
                           photons_done=self.photons_done, partial=not self.done)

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


def _check_closure(terms: np.ndarray, batch_photons: int):
    """Emitted units must equal the sum of the other terms exactly (up to float64 rounding)."""
    emitted = terms[0]
    residual = np.abs(emitted - terms[1:].sum(axis=0))
    scale = max(float(emitted.sum()), 1.0)
    if float(residual.max(initial=0.0)) > 1e-12 * scale + 64.0:
        raise RuntimeError(
            f"energy ledger of a batch of {batch_photons} photons does not close "
            f"(residual {residual.max():.6g} of {scale:.6g} units): a 64-bit tally overflowed; "
            "lower dispatch_photons/raise batches")
