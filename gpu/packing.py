"""Turn a core scene into the flat arrays the trace shader reads (see shaders/*.glsl for layouts).

Geometry is recentred on the scene's bounding-box centre in float64 before it becomes float32, so
a greenhouse in projected map coordinates keeps its precision.
"""

from __future__ import annotations

import os
import time
import warnings

import numpy as np

from ..core.geometry.bvh import build_bvh
from ..core.errors import InputError
from ..core.geometry.triangles import GeometryWarning, zero_area_faces
from ..core.optics.material import KIND_FRESNEL
from ..core.geometry.scene import Scene
from ..core.spectra.spectrum import SpectralGrid
from .contract import RECORD_VEC4S

UNITS_PER_PHOTON = 2**32
NO_FACE_SLOT = 0xFFFFFFFF
BLOCKERS = "(not measured)"  # the shared tally slot of objects traced with measured=False
BVH_WIDTH_ENV = "GREENFLUX_BVH_WIDTH"


def scene_frame(scene: Scene):
    """(origin, extent_m, bounds) of a packed scene: coordinates are stored relative to the centre
    of its float64 bounding box (float32 keeps its precision far from the world origin)."""
    lo, hi = scene.bounds()
    return 0.5 * (lo + hi), float(np.max(hi - lo)) or 1.0, (lo, hi)


class PackedGeometry:
    """Triangles in BVH leaf order, BVH nodes, per-triangle (object, face slot), face slices."""

    def __init__(self, scene: Scene):
        t0 = time.perf_counter()
        self.origin, self.extent_m, self.bounds = scene_frame(scene)
        tris, obj, slot, material = [], [], [], []
        self.materials: list = []  # distinct materials, in first-use order
        material_index: dict[int, int] = {}
        self.face_slices: dict[str, slice] = {}
        self.areas_m2: dict[str, tuple] = {}  # measured object → (area, per-face-row areas or None)
        face_count = 0
        # Tally slots: one per measured object, one shared by all blockers (measured=False).
        measured = [m.name for m in scene.meshes if m.measured]
        self.object_names = measured + ([BLOCKERS] if len(measured) < len(scene.meshes) else [])
        slot_of = {name: i for i, name in enumerate(measured)}
        for mesh in scene.meshes:
            t = mesh.triangles - self.origin
            degenerate = zero_area_faces(t)
            if len(degenerate):
                warnings.warn(f"object {mesh.name!r}: {len(degenerate)} zero-area face(s) (first: face "
                              f"{int(degenerate[0])}); they cannot be hit and absorb nothing",
                              GeometryWarning, stacklevel=2)
            tris.append(t)
            obj.append(np.full(len(t), slot_of.get(mesh.name, len(measured)), dtype=np.uint32))
            for m in mesh.materials:
                material_index.setdefault(id(m), len(self.materials))
                if material_index[id(m)] == len(self.materials):
                    self.materials.append(m)
            if mesh.measured:
                areas = mesh.face_areas_m2()
                rows = np.bincount(mesh.face_groups, weights=areas, minlength=mesh.face_result_count) \
                    if mesh.per_face else None
                self.areas_m2[mesh.name] = (float(areas.sum()), rows)
            lookup = np.array([material_index[id(m)] for m in mesh.materials], dtype=np.uint32)
            material.append(lookup[mesh.face_materials])
            if mesh.per_face:  # one tally slot per face, or per face group
                rows = mesh.face_result_count
                slot.append((face_count + mesh.face_groups).astype(np.uint32))
                self.face_slices[mesh.name] = slice(face_count, face_count + rows)
                face_count += rows
            else:
                slot.append(np.full(len(t), NO_FACE_SLOT, dtype=np.uint32))
        self.face_count = face_count
        tris = np.concatenate(tris)
        self.pack_seconds = time.perf_counter() - t0
        bvh = build_bvh(tris)
        self.bvh_seconds = bvh.build_seconds
        self.bvh_depth = bvh.depth()
        order = bvh.order
        t = tris[order]
        packed = np.zeros((len(t), RECORD_VEC4S.TRIANGLE, 4), dtype=np.float32)
        packed[:, 0, :3] = t[:, 0]
        packed[:, 1, :3] = t[:, 1] - t[:, 0]
        packed[:, 2, :3] = t[:, 2] - t[:, 0]
        self.triangles = packed
        self.tri_info = np.stack([np.concatenate(obj)[order], np.concatenate(slot)[order]], axis=1)
        self.tri_material = np.concatenate(material)[order]
        self.bvh_width = bvh_width()
        self.nodes = pack_wide_nodes(bvh) if self.bvh_width == 4 else pack_nodes(bvh)
        self.triangle_count = len(t)

    @property
    def ray_offset_m(self) -> float:
        """Least offset of a scattered ray's origin off the surface, m: one float32 ulp of the scene
        size. The shader's offset is 8 ulps of the hit triangle's coordinates (shaders/trace.comp
        scatter_origin), so it shrinks with the local coordinates; until 2026-12 it was a fixed
        2e-6 × scene size, which let light skip mm detail in a km scene (tests/gpu/test_extremes.py)."""
        return 2.0**-23 * self.extent_m


def _child_code(bvh, child: int, inner_index: np.ndarray) -> int:
    if bvh.count[child] > 0:
        return ~((int(bvh.first[child]) << 3) | (int(bvh.count[child]) - 1))
    return int(inner_index[child])


def _depth_first_rank(bvh) -> np.ndarray:
    """Preorder (node, left subtree, right subtree) rank of every inner node, in id order: a
    node's left child is packed right after it, and each subtree is one contiguous run."""
    levels, frontier = [], np.zeros(1, np.int64)
    while frontier.size:
        frontier = frontier[bvh.count[frontier] == 0]
        if frontier.size:
            levels.append(frontier)
            frontier = np.concatenate([bvh.left[frontier], bvh.right[frontier]]).astype(np.int64)
    size = np.zeros(len(bvh.count), np.int64)          # inner nodes in each subtree
    for ids in reversed(levels):
        size[ids] = 1 + size[bvh.left[ids]] + size[bvh.right[ids]]
    rank = np.zeros(len(bvh.count), np.int64)
    for ids in levels:
        rank[bvh.left[ids]] = rank[ids] + 1
        rank[bvh.right[ids]] = rank[ids] + 1 + size[bvh.left[ids]]
    return rank[np.flatnonzero(bvh.count == 0)]


def pack_nodes(bvh) -> np.ndarray:
    """Inner nodes as 4 vec4 (left box + left code, right box + right code); root first."""
    inner = np.flatnonzero(bvh.count == 0)
    if len(inner) == 0:  # a single leaf: wrap it in a root whose right child no ray can meet
        out = np.zeros((1, RECORD_VEC4S.BVH_NODE, 4), dtype=np.float32)
        out[0, 0, :3], out[0, 1, :3] = bvh.node_min[0], bvh.node_max[0]
        # A point box at (3e38, 3e38, 3e38): the slab test meets it only beyond t = 3e38 (the
        # traversal's t_max), as |1/d| >= 1 on every axis. (An inverted box, min > max, does not
        # work: the slab test orders each axis's two planes, so every ray met it and tested the
        # leaf's first triangle a second time; found by the traversal counters.)
        out[0, 2, :3], out[0, 3, :3] = np.float32(3e38), np.float32(3e38)
        codes = np.array([_child_code(bvh, 0, None), ~0], dtype=np.int32)
        out[0, 0, 3], out[0, 1, 3] = codes.view(np.float32)
        return out
    if inner[0] != 0:
        raise AssertionError("BVH root must be node 0")
    if int(bvh.first[bvh.count > 0].max(initial=0)) >= 1 << 28 or int(bvh.count.max()) > 8:
        raise InputError("scene too large for the BVH leaf encoding (2^28 triangles, leaves of <= 8)")
    inner_index = np.full(len(bvh.count), -1, dtype=np.int64)
    inner_index[inner] = _depth_first_rank(bvh)
    inner = inner[np.argsort(inner_index[inner])]
    left, right = bvh.left[inner], bvh.right[inner]
    out = np.zeros((len(inner), RECORD_VEC4S.BVH_NODE, 4), dtype=np.float32)
    out[:, 0, :3], out[:, 1, :3] = bvh.node_min[left], bvh.node_max[left]
    out[:, 2, :3], out[:, 3, :3] = bvh.node_min[right], bvh.node_max[right]

    def codes(children):
        leaf = bvh.count[children] > 0
        code = np.where(leaf, ~((bvh.first[children].astype(np.int64) << 3) | (bvh.count[children] - 1)),
                        inner_index[children])
        return code.astype(np.int32).view(np.float32)

    out[:, 0, 3], out[:, 1, 3] = codes(left), codes(right)
    return out


def bvh_width() -> int:
    """Children per node of a flat scene's BVH on the GPU: 2 (:func:`pack_nodes`) unless
    ``GREENFLUX_BVH_WIDTH=4`` asks for the 4-wide nodes (:func:`pack_wide_nodes`). On llvmpipe the
    wide nodes halve the node visits but not the time (Mesa 25: 0.91-1.24× in six pairs, Mesa 22.3:
    0.85-0.98×, PERFORMANCE.md), so binary stays the default until a GPU shows otherwise
    (``python -m greenflux.benchmarks.gpu_bench`` times both)."""
    asked = os.environ.get(BVH_WIDTH_ENV, "").strip() or "2"
    if asked not in ("2", "4"):
        raise ValueError(f"{BVH_WIDTH_ENV}={asked!r}: choose 2 or 4")
    return int(asked)


def pack_wide_nodes(bvh) -> np.ndarray:
    """The binary tree collapsed to 4-wide nodes (RECORD_VEC4S.WIDE_BVH_NODE = 7 vec4 each): the
    binary inner nodes at even depth, each holding its children, or its inner children's
    children, as slots. The boxes are stored component-wise (min x, min y, min z, max x, max y,
    max z of the four slots, then their codes), so one vec4 slab test meets all four
    (shaders/bvh.glsl). Codes as in :func:`pack_nodes` (< 0 a leaf, > 0 a node), 0 for an empty
    slot, whose box is the far point (3e38, 3e38, 3e38). Nodes in the binary tree's preorder, so
    every subtree is one contiguous run; the root first."""
    count, left, right = bvh.count, bvh.left.astype(np.int64), bvh.right.astype(np.int64)
    if int(bvh.first[count > 0].max(initial=0)) >= 1 << 28 or int(count.max()) > 8:
        raise InputError("scene too large for the BVH leaf encoding (2^28 triangles, leaves of <= 8)")
    depth, frontier, level = np.zeros(len(count), np.int64), np.zeros(1, np.int64), 0
    while frontier.size:
        depth[frontier] = level
        frontier = frontier[count[frontier] == 0]
        frontier, level = np.concatenate([left[frontier], right[frontier]]), level + 1
    if count[0] > 0:  # the root is a leaf: one node, one slot
        slots = np.array([[0, -1, -1, -1]], np.int64)
        index = np.zeros(len(count), np.int64)
    else:
        inner = np.flatnonzero(count == 0)
        rank = np.empty(len(count), np.int64)
        rank[inner] = _depth_first_rank(bvh)
        wide = inner[depth[inner] % 2 == 0]
        wide = wide[np.argsort(rank[wide], kind="stable")]
        index = np.zeros(len(count), np.int64)
        index[wide] = np.arange(len(wide))
        a, b = left[wide], right[wide]
        a_in, b_in = count[a] == 0, count[b] == 0
        slots = np.stack([np.where(a_in, left[a], a), np.where(a_in, right[a], -1),
                          np.where(b_in, left[b], b), np.where(b_in, right[b], -1)], axis=1)
    used = slots >= 0
    at = np.where(used, slots, 0)
    leaf = count[at] > 0
    codes = np.where(leaf, ~((bvh.first[at].astype(np.int64) << 3) | (count[at] - 1)), index[at])
    codes = np.where(used, codes, 0).astype(np.int32)
    out = np.empty((len(slots), RECORD_VEC4S.WIDE_BVH_NODE, 4), dtype=np.float32)
    far = np.float32(3e38)
    for axis in range(3):
        out[:, axis, :] = np.where(used, bvh.node_min[at, axis], far)
        out[:, 3 + axis, :] = np.where(used, bvh.node_max[at, axis], far)
    out[:, 6, :] = codes.view(np.float32)
    return out


def wide_depth(binary_depth: int) -> int:
    """Levels of the 4-wide tree collapsed from a binary tree of ``binary_depth`` edges."""
    return (binary_depth + 1) // 2


def shader_optics(events: np.ndarray) -> np.ndarray:
    """(…, 2 sides, 4 events) fractions of the incident flux (diffuse R, specular R, diffuse T,
    direct T) → (…, 2, 4): per side (absorptance, then the cumulative shares of the scattered
    light up to diffuse R, specular R and diffuse T; direct T takes the rest), as
    shaders/surface.glsl reads them.

    Absorptance is formed here in float64: 1 - R - T evaluated in float32 on the GPU loses a small
    absorptance next to R ≈ 1 (R = 1 - 1e-7 is 1 - 1.19e-7 in float32, 1 - 1e-10 is 1.0).
    """
    scattered = events.sum(axis=-1)
    safe = np.where(scattered > 0.0, scattered, 1.0)[..., None]
    cum = np.cumsum(events, axis=-1)[..., :3] / safe
    cum = np.where(scattered[..., None] > 0.0, cum, 1.0)
    return np.concatenate([np.clip(1.0 - scattered, 0.0, 1.0)[..., None], np.clip(cum, 0.0, 1.0)], axis=-1)


def material_records(materials, grid) -> tuple[np.ndarray, np.ndarray, dict]:
    """Per (material, bucket, side) shader records, per-material parameters (kind, shininess,
    n, haze) and the material features. A Fresnel cover's record holds its internal
    transmittance at normal incidence in x; the shader forms its events at each hit's angle."""
    events = np.stack([m.bucket_events(grid) for m in materials])  # (materials, buckets, 2, 4)
    records = shader_optics(events)
    params = np.array([m.shader_params() for m in materials], dtype=np.float64)
    fresnel = params[:, 0] == KIND_FRESNEL
    for i in np.flatnonzero(fresnel):
        tau0 = materials[i].internal_transmittance_buckets(grid)
        records[i] = 0.0
        records[i, :, :, 0] = tau0[:, None]
    features = {
        "HAS_TRANSMISSION": bool(np.any(events[..., 2:] > 0.0) or fresnel.any()),
        "HAS_SPECULAR": bool(np.any(events[..., 1] > 0.0) or fresnel.any()),
        "HAS_DIRECT_TRANSMISSION": bool(np.any(events[..., 3] > 0.0) or fresnel.any()),
        "HAS_GLOSSY": bool(np.any(params[:, 1] >= 0.0) and np.any(events[..., 1] > 0.0)),
        "HAS_FRESNEL": bool(fresnel.any()),
    }
    return records, params, features


class SpectralTables:
    """Spectral channels of one trace and the per-lamp tables the shader samples from.

    ``strategy``: "grey" (all materials grey: one channel per distinct lamp spectrum, expanded to
    buckets on the host, exact), "full" or "sampled" (one channel per bucket).
    """

    def __init__(self, scene: Scene, grid: SpectralGrid, requested: str, bounds, materials):
        self.grid = grid
        self.materials = materials
        optics, self.material_params, self.material_features = material_records(self.materials, grid)
        self.has_transmission = self.material_features["HAS_TRANSMISSION"]
        lamp_w = np.stack([lamp.bucket_power_w(grid, bounds) for lamp in scene.lamps])  # (lamps, buckets)
        for lamp, row in zip(scene.lamps, lamp_w):
            if not np.all(np.isfinite(row)):
                raise InputError(f"lamp {lamp.name!r}: power is not finite")
        self.lamp_power_w = lamp_w.sum(axis=1)
        self.total_power_w = float(self.lamp_power_w.sum())
        if self.total_power_w <= 0.0:
            raise InputError("the lamps emit no power inside the traced wavelength range "
                             f"{grid.start_nm:g}-{grid.end_nm:g} nm")
        shape = lamp_w / np.where(self.lamp_power_w > 0, self.lamp_power_w, 1.0)[:, None]
        cdf = np.cumsum(self.lamp_power_w) / self.total_power_w
        cdf[-1] = 1.0
        self.lamp_cdf = cdf.astype(np.float32)
        grey = all(m.is_grey(grid) for m in self.materials)
        self.strategy = "grey" if requested == "auto" and grey else ("full" if requested == "auto" else requested)
        if self.strategy == "grey":
            groups, self.lamp_group = np.unique(np.round(shape, 15), axis=0, return_inverse=True)
            self.lamp_group = self.lamp_group.reshape(-1).astype(np.int32)
            self.channel_shape = np.stack([shape[self.lamp_group == g][0] for g in range(len(groups))])
            self.optics = np.repeat(optics[:, :1, :], len(groups), axis=1)
        else:
            self.lamp_group = np.zeros(len(scene.lamps), dtype=np.int32)
            self.channel_shape = np.eye(grid.n_buckets)
            self.optics = optics
        self.n_channels = self.channel_shape.shape[0]
        # The shader's optics buffer: records (materials, channels, sides), then one vec4 of
        # parameters per material at OPTICS_PARAMS_BASE.
        self.optics_base = self.optics.shape[0] * self.optics.shape[1] * 2
        self.optics_buffer = np.concatenate([self.optics.reshape(-1, 4), self.material_params]).astype(np.float32)
        # Full: each photon starts with its lamp's spectrum in integer units (rounded once, here).
        self.lamp_units = np.rint(shape * UNITS_PER_PHOTON).astype(np.uint64)
        channel_cdf = np.cumsum(shape, axis=1)
        channel_cdf /= np.where(channel_cdf[:, -1:] > 0, channel_cdf[:, -1:], 1.0)
        channel_cdf[:, -1] = 1.0
        self.channel_cdf = channel_cdf.astype(np.float32)

    def emitted_units(self, lamp_counts: np.ndarray) -> np.ndarray:
        """Units emitted per channel by ``lamp_counts`` photons of each lamp (grey and full)."""
        counts = lamp_counts.astype(np.float64)
        if self.strategy == "grey":
            return np.bincount(self.lamp_group, weights=counts, minlength=self.n_channels) * UNITS_PER_PHOTON
        return counts @ self.lamp_units.astype(np.float64)


class PackedSensors:
    """Sensor triangles in their own BVH (sensors never block light), as one vec4 buffer: inner
    nodes (4 vec4 each, as the scene's) then triangles (3 vec4: v0 + cell slot bits, e1 +
    two-sided flag, e2), recentred on the scene's origin. ``cell_slices``: rows per sensor."""

    def __init__(self, scene: Scene, origin: np.ndarray):
        tris, slot, sided = [], [], []
        self.cell_slices: dict[str, slice] = {}
        self.cell_areas_m2: dict[str, np.ndarray] = {}
        count = 0
        for sensor in scene.sensors:
            tris.append(sensor.triangles - origin)
            slot.append(count + sensor.cells)
            sided.append(np.full(len(sensor.faces), 1.0 if sensor.two_sided else 0.0))
            self.cell_slices[sensor.name] = slice(count, count + sensor.cell_count)
            self.cell_areas_m2[sensor.name] = sensor.cell_areas_m2()
            count += sensor.cell_count
        self.cell_count = count
        tris = np.concatenate(tris)
        bvh = build_bvh(tris)
        self.bvh_depth = bvh.depth()
        t = tris[bvh.order]
        packed = np.zeros((len(t), RECORD_VEC4S.TRIANGLE, 4), dtype=np.float32)
        packed[:, 0, :3], packed[:, 1, :3], packed[:, 2, :3] = t[:, 0], t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
        packed[:, 0, 3] = np.concatenate(slot)[bvh.order].astype(np.uint32).view(np.float32)
        packed[:, 1, 3] = np.concatenate(sided)[bvh.order]
        nodes = pack_nodes(bvh)
        self.triangle_base = RECORD_VEC4S.BVH_NODE * len(nodes)  # vec4 index of the first triangle
        self.data = np.concatenate([nodes.reshape(-1, 4), packed.reshape(-1, 4)])
        self.triangle_count = len(t)
