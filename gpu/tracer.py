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
    scene.check_traceable()
    t_start = time.perf_counter()
    geometry = PackedGeometry(scene)
    spectra = SpectralTables(scene, settings.wavelengths, settings.spectral, geometry.bounds)
    ctx = context or get_context()
    with ctx:  # make it current: another context (e.g. OSMesa) may be current on this thread
        return _run(ctx, scene, settings, geometry, spectra, t_start)


def _run(ctx, scene, settings, geometry, spectra, t_start) -> TraceResult:
    defines = _defines(scene, geometry, spectra, settings)
    t_compile = time.perf_counter()
    program = program_for(ctx, "trace.comp", defines)
    compile_s = time.perf_counter() - t_compile

    nc, nobj = spectra.n_channels, len(scene.meshes)
    lamps = _pack_lamps(scene, geometry.bounds, geometry.origin, spectra.lamp_group)
    inputs = {
        0: geometry.nodes, 1: geometry.triangles, 2: geometry.tri_info.astype(np.uint32),
        3: spectra.object_material, 4: lamps, 5: spectra.lamp_cdf,
        6: spectra.optics.astype(np.float32),
    }
    if spectra.strategy == "full":
        inputs[10] = spectra.lamp_units
    elif spectra.strategy == "sampled":
        inputs[10] = spectra.channel_cdf
    buffers = [ctx.buffer(np.ascontiguousarray(a).tobytes()) for a in inputs.values()]
    for binding, buf in zip(inputs, buffers):
        buf.bind_to_storage_buffer(binding)
    ledger_slots = CATEGORIES * nc + len(scene.lamps) + 1
    sizes = {7: nobj * nc, 8: max(1, geometry.face_count * nc), 9: ledger_slots}
    tallies = {b: ctx.buffer(reserve=8 * n) for b, n in sizes.items()}
    for binding, buf in tallies.items():
        buf.bind_to_storage_buffer(binding)
    gpu_bytes = sum(b.size for b in buffers) + sum(b.size for b in tallies.values())

    program["u_max_depth"] = settings.max_depth
    program["u_ray_offset"] = geometry.ray_offset_m
    for name, value in (("u_min_power", settings.min_power), ("u_roulette", settings.roulette)):
        if name in program:
            program[name] = value
    program["u_seed_lo"], program["u_seed_hi"] = settings.seed & 0xFFFFFFFF, settings.seed >> 32

    stats = BatchStatistics(settings.photons, settings.batches)
    watts_per_unit = spectra.total_power_w / settings.photons / UNITS_PER_PHOTON
    shape = spectra.channel_shape  # (channels, buckets)
    segments = 0
    first = 0
    t_trace = time.perf_counter()
    try:
        for batch_photons in settings.batch_sizes():
            for buf in tallies.values():
                buf.clear()
            done = 0
            while done < batch_photons:
                n = min(settings.dispatch_photons, batch_photons - done)
                start = first + done
                program["u_photons"] = n
                program["u_first_lo"], program["u_first_hi"] = start & 0xFFFFFFFF, start >> 32
                program.run(group_x=(n + WORKGROUP_SIZE - 1) // WORKGROUP_SIZE)
                done += n
            first += batch_photons
            obj = _read_u64(tallies[7], sizes[7]).astype(np.float64).reshape(nobj, nc)
            face = _read_u64(tallies[8], sizes[8]).astype(np.float64)[: geometry.face_count * nc]
            ledger = _read_u64(tallies[9], ledger_slots)
            segments += int(ledger[-1])
            lamp_counts = ledger[CATEGORIES * nc: CATEGORIES * nc + len(scene.lamps)]
            cat = ledger[: CATEGORIES * nc].astype(np.float64).reshape(CATEGORIES, nc)
            emitted = cat[EMITTED] if spectra.strategy == "sampled" else spectra.emitted_units(lamp_counts)
            terms = np.stack([emitted, obj.sum(axis=0), cat[ESCAPED], cat[CUT_DEPTH], cat[CUT_POWER],
                              cat[ROULETTE_LOST] - cat[ROULETTE_GAIN], cat[REWEIGHT_LOST] - cat[REWEIGHT_GAIN]])
            _check_closure(terms, batch_photons)
            ledger_w = terms @ shape * watts_per_unit
            obj_w = obj @ shape * watts_per_unit
            face_w = face.reshape(-1, nc) @ shape * watts_per_unit
            stats.add(batch_photons, object=obj_w, object_total=obj_w.sum(axis=1), face=face_w,
                      face_total=face_w.sum(axis=1), ledger=ledger_w, ledger_total=ledger_w.sum(axis=1))
    finally:
        for buf in buffers + list(tallies.values()):
            buf.release()
    trace_s = time.perf_counter() - t_trace
    timings = {"pack_s": geometry.pack_seconds, "bvh_build_s": geometry.bvh_seconds, "compile_s": compile_s,
               "trace_s": trace_s, "total_s": time.perf_counter() - t_start, "gpu_bytes": gpu_bytes,
               "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}
    return TraceResult(settings.wavelengths, settings, [m.name for m in scene.meshes], geometry.face_slices,
                       stats, spectral_strategy=spectra.strategy, segments=segments, timings=timings,
                       device=describe(ctx), lamp_power_w=spectra.lamp_power_w)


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
