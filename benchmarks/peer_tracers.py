"""The two CPU peers of `python -m greenflux bench-peers` (benchmarks/peers.py): the paper's
complex scene as arrays, and the same photon tracer written with Mitsuba 3 (``llvm_ad_spectral``)
and with Embree through ``embreex`` (see peers.py for the estimator they share with GreenFlux)."""

from __future__ import annotations

import atexit
import os
import re
from glob import glob
from importlib import metadata

import numpy as np

BATCHES = 16
MAX_DEPTH = 10
RAY_OFFSET_M = 1e-5  # Embree: new origins this far off the surface, on the side the photon leaves


# -- the scene as arrays ---------------------------------------------------------------------------
def scene_arrays(scene):
    """(triangles (m, 3, 3) float64 m, object index of each triangle, object names, spot, R) of a
    scene lit by one hard-edged spot whose every surface is the same grey diffuse reflector R on
    both sides: the only kind of scene the peers' loops trace, so anything else is refused."""
    from ..core.light.lamps import SpotLamp

    if len(scene.lamps) != 1 or not isinstance(scene.lamps[0], SpotLamp) or scene.lamps[0].soft_edge:
        raise ValueError("bench-peers needs one spot lamp without a soft edge")
    surfaces = {(m.reflectance, m.reflectance_back, m.transmittance, m.transmittance_back, m.specular,
                 m.direct_transmittance) for mesh in scene.meshes for m in mesh.materials}
    (r, r_back, *others), = surfaces if len(surfaces) == 1 else [(None, None)]
    if not isinstance(r, float) or r != r_back or any(others):
        raise ValueError("bench-peers needs one grey, two-sided, purely diffuse reflector on every surface")
    triangles = np.concatenate([m.triangles for m in scene.meshes])
    owner = np.concatenate([np.full(len(m.faces), i, dtype=np.int64) for i, m in enumerate(scene.meshes)])
    return triangles, owner, [m.name for m in scene.meshes], scene.lamps[0], r


def batch_means(tallies: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(totals, 1σ errors) from per-batch tallies (batches, objects) of equal-size batches."""
    b = len(tallies)
    return tallies.sum(axis=0), np.sqrt(b) * tallies.std(axis=0, ddof=1)


def cone_directions(u: np.ndarray, axis, cos_max: float) -> np.ndarray:
    """Unit directions uniform in solid angle within acos(cos_max) of ``axis``, from u (n, 2) in [0, 1)."""
    cos_t = 1.0 - u[:, 0] * (1.0 - cos_max)
    return about(np.broadcast_to(np.asarray(axis, dtype=np.float64), (len(u), 3)), cos_t, 2 * np.pi * u[:, 1])


def about(n: np.ndarray, cos_t: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Directions at polar cos_t and azimuth phi about unit vectors n (m, 3) (Duff et al. 2017 basis)."""
    x, y, z = n[:, 0], n[:, 1], n[:, 2]
    sign = np.where(z >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + z)
    b = x * y * a
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t * cos_t))
    cx, cy = sin_t * np.cos(phi), sin_t * np.sin(phi)
    out = np.empty_like(n)
    out[:, 0] = (1.0 + sign * x * x * a) * cx + b * cy + x * cos_t
    out[:, 1] = sign * b * cx + (sign + y * y * a) * cy + y * cos_t
    out[:, 2] = -sign * x * cx - y * cy + z * cos_t
    return out


# -- the three photon tracers: each returns (per-batch tallies (BATCHES, objects) W, segments) --------
_EMBREE: dict = {}  # per worker process: the Embree scene and what the photon loop needs


def _embree_start(triangles, owner, objects, lamp, r):
    from embreex import mesh_construction, rtcore_scene

    rt = rtcore_scene.EmbreeScene()
    mesh_construction.TriangleMesh(rt, triangles.astype(np.float32))
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    _EMBREE.update(rt=rt, owner=owner, objects=objects, lamp=lamp, r=r,
                   normals=normals / np.linalg.norm(normals, axis=1, keepdims=True))


def _embree_chunk(first: int, n: int, photons: int, seed: int):
    """Photons first .. first + n of ``photons``: (per-batch tallies, flat, W; segments)."""
    rt, owner, normals, lamp, r = (_EMBREE[k] for k in ("rt", "owner", "normals", "lamp", "r"))
    position, axis, cos_max, power_w = lamp
    objects = _EMBREE["objects"]
    slots = BATCHES * objects
    rng = np.random.default_rng([seed, first])
    slot = (np.arange(first, first + n, dtype=np.int64) * BATCHES // photons) * objects
    d = cone_directions(rng.random((n, 2)), axis, cos_max)
    o = np.broadcast_to(np.asarray(position, dtype=np.float64), (n, 3))
    power = np.full(n, power_w / photons)
    tally, segments = np.zeros(slots), 0
    for depth in range(MAX_DEPTH):
        hit = rt.run(np.ascontiguousarray(o, dtype=np.float32), d.astype(np.float32), output=1)
        segments += len(d)
        keep = np.flatnonzero(hit["primID"] >= 0)
        prim, dist = hit["primID"][keep], hit["tfar"][keep].astype(np.float64)
        o, d, power, slot = o[keep], d[keep], power[keep], slot[keep]
        tally += np.bincount(slot + owner[prim], weights=power * (1.0 - r), minlength=slots)
        if depth + 1 == MAX_DEPTH or not len(keep):
            break
        power = power * r
        n_face = normals[prim]
        n_in = n_face * np.where(np.einsum("ij,ij->i", d, n_face) < 0.0, 1.0, -1.0)[:, None]
        u = rng.random((len(keep), 2))
        o = o + d * dist[:, None] + n_in * RAY_OFFSET_M
        d = about(n_in, np.sqrt(1.0 - u[:, 0]), 2 * np.pi * u[:, 1])  # cosine-distributed
    return tally, segments


def embree_tracer(scene):
    """Embree 4 via embreex: numpy wavefronts of 2^16 photons, one worker process per CPU core
    (embreex's ``run`` holds the GIL, so threads would share one core)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from embreex import rtcore

    triangles, owner, names, lamp, r = scene_arrays(scene)
    spot = (tuple(lamp.position), tuple(lamp.direction), lamp.cos_outer, lamp.power)
    workers = len(os.sched_getaffinity(0))
    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_embree_start, initargs=(triangles, owner, len(names), spot, r))
    atexit.register(pool.shutdown)

    def trace(photons, seed):
        step = 1 << 16
        starts = list(range(0, photons, step))
        parts = list(pool.map(_embree_chunk, starts, [min(step, photons - f) for f in starts],
                              [photons] * len(starts), [seed] * len(starts)))
        return sum(p[0] for p in parts).reshape(BATCHES, len(names)), sum(p[1] for p in parts)

    embree = str(rtcore.EmbreeDevice()).strip().replace("Embree version:  ", "Embree ")
    return trace, names, f"embreex {metadata.version('embreex')}", f"{embree}, {workers} worker processes"


MIN_LLVM = 17  # Dr.Jit 1.5 emits llvm.maximum; LLVM 15 (Mesa's here) and 16 abort on it ("Cannot select: fmaximum")


def libllvm_path() -> str:
    """DRJIT_LIBLLVM_PATH if set, else the newest system libLLVM of version MIN_LLVM or later."""
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        return os.environ["DRJIT_LIBLLVM_PATH"]
    found = {}
    for path in sorted(glob("/usr/lib/*/libLLVM*.so*") + glob("/usr/lib/llvm-*/lib/libLLVM*.so*")):
        m = re.search(r"libLLVM(?:-|\.so\.)(\d+)", os.path.basename(path))
        if m:
            found.setdefault(int(m.group(1)), path)
    if not found or max(found) < MIN_LLVM:
        have = ", ".join(f"LLVM {v}" for v in sorted(found)) or "none"
        raise RuntimeError(f"Dr.Jit's LLVM backend needs libLLVM >= {MIN_LLVM} (found: {have}; LLVM 15 and 16 "
                           "abort on llvm.maximum); Debian: apt-get install libllvm19, or set DRJIT_LIBLLVM_PATH")
    return found[max(found)]


def mitsuba_tracer(scene):
    """Mitsuba 3 (llvm_ad_spectral): wavefronts of 2^20 photons, compacted after every bounce."""
    os.environ["DRJIT_LIBLLVM_PATH"] = libllvm_path()
    import drjit as dr
    import mitsuba as mi
    mi.set_variant("llvm_ad_spectral")

    triangles, owner, names, lamp, r = scene_arrays(scene)
    props = mi.Properties()
    props["bsdf"] = mi.load_dict({"type": "twosided", "material": {
        "type": "diffuse", "reflectance": {"type": "spectrum", "value": r}}})
    mesh = mi.Mesh("greenhouse", 3 * len(triangles), len(triangles), props=props)
    params = mi.traverse(mesh)
    params["vertex_positions"] = mi.Float(triangles.astype(np.float32).ravel())
    params["faces"] = mi.UInt32(np.arange(3 * len(triangles), dtype=np.uint32))
    params.update()
    up = [1.0, 0.0, 0.0] if abs(lamp.direction[0]) < 0.9 else [0.0, 1.0, 0.0]
    mi_scene = mi.load_dict({"type": "scene", "mesh": mesh, "spot": {
        "type": "spot", "cutoff_angle": lamp.half_angle, "beam_width": lamp.half_angle,
        "to_world": mi.ScalarTransform4f().look_at(origin=list(lamp.position),
                                                   target=list(lamp.position + lamp.direction), up=up)}})
    spot, owner_of = mi_scene.emitters()[0], mi.UInt32(owner.astype(np.uint32))
    ctx = mi.BSDFContext(mi.TransportMode.Importance)
    slots = BATCHES * len(names)

    def chunk(tally, first, n, photons, seed):
        index = dr.arange(mi.UInt32, n) + dr.opaque(mi.UInt32, first)
        slot = mi.UInt32(mi.UInt64(index) * BATCHES // dr.opaque(mi.UInt64, photons)) * len(names)
        state, sequence = mi.sample_tea_32(dr.opaque(mi.UInt32, seed), index)  # decorrelated streams
        rng = mi.PCG32(n, mi.UInt64(state), mi.UInt64(sequence))
        u = mi.Point2f(rng.next_float32(), rng.next_float32())
        # Directions uniform in the cone (the spot uses one of the two 2D samples); the returned weight
        # is only the wavelength sampling's, which a grey scene does not see: every photon carries P/N.
        ray, _ = spot.sample_ray(0.0, rng.next_float32(), u, u)
        power = dr.zeros(mi.Float, n) + dr.opaque(mi.Float, lamp.power / photons)
        segments = 0
        for depth in range(MAX_DEPTH):
            si = mi_scene.ray_intersect(ray, mi.RayFlags.All, False)  # incoherent rays
            dr.eval(si)
            segments += n if depth == 0 else dr.width(ray)  # the spot's rays share one (width-1) origin
            hit = si.is_valid()
            bs, weight = si.bsdf().sample(ctx, si, rng.next_float32(),
                                          mi.Point2f(rng.next_float32(), rng.next_float32()), hit)
            # weight = R for the sampled direction (0 for a grazing hit, which then absorbs everything)
            obj = dr.gather(mi.UInt32, owner_of, si.prim_index, hit)
            dr.scatter_reduce(dr.ReduceOp.Add, tally, mi.Float64(power * (1.0 - weight[0])), slot + obj, hit)
            if depth + 1 == MAX_DEPTH:
                break
            power = power * weight[0]
            ray = si.spawn_ray(si.to_world(bs.wo))
            alive = hit & (power > 0.0)
            dr.eval(tally, ray, power, alive, rng)  # one kernel: the samples are drawn once
            keep = dr.compress(alive)
            if dr.width(keep) == 0:
                break
            ray, power = dr.gather(mi.Ray3f, ray, keep), dr.gather(mi.Float, power, keep)
            slot, rng = dr.gather(mi.UInt32, slot, keep), dr.gather(mi.PCG32, rng, keep)
            dr.eval(ray, power, slot, rng)
        return segments

    def trace(photons, seed):
        tally, segments, step = dr.zeros(mi.Float64, slots), 0, 1 << 20
        for first in range(0, photons, step):
            segments += chunk(tally, first, min(step, photons - first), photons, seed)
            dr.eval(tally)
        return tally.numpy().reshape(BATCHES, len(names)), segments

    llvm = ".".join(map(str, dr.detail.llvm_version()))
    return (trace, names, f"mitsuba {mi.__version__}, drjit {dr.__version__}",
            f"Dr.Jit on LLVM {llvm} ({os.environ['DRJIT_LIBLLVM_PATH']})")


# -- one engine, in this process -------------------------------------------------------------------
