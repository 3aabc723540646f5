"""Two-level packing for scenes with instances: one BVH per prototype, a top-level BVH over the
instances' boxes (shaders/instances.glsl).

The scene's plain meshes become one more prototype (the "world" prototype, in recentred world
coordinates) placed once by the identity. Every placement is an instance record of 8 vec4:
inverse affine rows (3; world → local, recentred), forward rows (3; local → world), ints (node
base, triangle base, object slot or -1 to take it from tri_info, face base or ~0) and (sign of the
determinant, -, -, -). Nodes: the top level first (root 0), then each prototype's, whose child
and leaf codes are relative to its own node and triangle bases. GPU memory: the unique triangles
and nodes plus 128 bytes per instance, and tallies per instance (faces only where asked).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..core.geometry.bvh import build_bvh
from ..core.geometry.triangles import GeometryWarning, zero_area_faces
from ..core.geometry.instances import transformed_box
from ..core.geometry.scene import Scene
from .contract import RECORD_VEC4S
from .packing import BLOCKERS, NO_FACE_SLOT, pack_nodes, scene_frame


class _Prototype:
    """One prototype's BVH-ordered triangles, nodes, tri_info and materials."""

    def __init__(self, triangles, tri_info, tri_material):
        bvh = build_bvh(triangles)
        self.depth = bvh.depth()
        self.build_s = bvh.build_seconds
        t = triangles[bvh.order]
        packed = np.zeros((len(t), RECORD_VEC4S.TRIANGLE, 4), dtype=np.float32)
        packed[:, 0, :3], packed[:, 1, :3], packed[:, 2, :3] = t[:, 0], t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
        self.triangles = packed
        self.tri_info = tri_info[bvh.order]
        self.tri_material = tri_material[bvh.order]
        self.nodes = pack_nodes(bvh)
        lo, hi = triangles.reshape(-1, 3).min(axis=0), triangles.reshape(-1, 3).max(axis=0)
        self.box = (lo, hi)


class PackedInstancedGeometry:
    """The same interface as gpu.packing.PackedGeometry, plus ``instances`` (records) and
    ``instance_count``; ``triangle_count`` counts unique (stored) triangles."""

    def __init__(self, scene: Scene):
        t0 = time.perf_counter()
        self.origin, self.extent_m, self.bounds = scene_frame(scene)
        tallied = scene.tallied_objects
        measured = [o.name for o in tallied if o.measured]
        self.object_names = measured + ([BLOCKERS] if len(measured) < len(tallied) else [])
        slot_of = {name: i for i, name in enumerate(measured)}
        blocker = len(measured)
        self.materials, material_index = [], {}

        def material_ids(mesh):
            for m in mesh.materials:
                if id(m) not in material_index:
                    material_index[id(m)] = len(self.materials)
                    self.materials.append(m)
            return np.array([material_index[id(m)] for m in mesh.materials], dtype=np.uint32)[mesh.face_materials]

        self.face_slices, self.areas_m2 = {}, {}
        face_count = 0
        prototypes, records = [], []  # records: (prototype index, forward 4×4 in recentred world, slot, face base)
        if scene.meshes:
            tris, info, mat = [], [], []
            for mesh in scene.meshes:
                t = mesh.triangles - self.origin
                _warn_degenerate(mesh.name, t)
                tris.append(t)
                mat.append(material_ids(mesh))
                slot = slot_of.get(mesh.name, blocker)
                faces = np.full(len(t), NO_FACE_SLOT, dtype=np.uint32)
                if mesh.per_face:
                    faces = (face_count + mesh.face_groups).astype(np.uint32)
                    self.face_slices[mesh.name] = slice(face_count, face_count + mesh.face_result_count)
                    face_count += mesh.face_result_count
                if mesh.measured:
                    areas = mesh.face_areas_m2()
                    rows = np.bincount(mesh.face_groups, weights=areas, minlength=mesh.face_result_count) \
                        if mesh.per_face else None
                    self.areas_m2[mesh.name] = (float(areas.sum()), rows)
                info.append(np.stack([np.full(len(t), slot, dtype=np.uint32), faces], axis=1))
            prototypes.append(_Prototype(np.concatenate(tris), np.concatenate(info), np.concatenate(mat)))
            records.append((0, np.eye(4), -1, 0))
        proto_index = {}
        for inst in scene.instances:
            proto = inst.prototype
            if proto.name not in proto_index:
                _warn_degenerate(proto.name, proto.triangles)
                proto_index[proto.name] = len(prototypes)
                local_rows = proto.face_groups.astype(np.uint32)
                info = np.stack([np.zeros(len(proto.faces), dtype=np.uint32), local_rows], axis=1)
                prototypes.append(_Prototype(proto.triangles, info, material_ids(proto)))
            forward = inst.transform.copy()
            forward[:3, 3] -= self.origin
            face_base = NO_FACE_SLOT
            if inst.per_face:
                face_base = face_count
                self.face_slices[inst.name] = slice(face_count, face_count + inst.face_result_count)
                face_count += inst.face_result_count
            if inst.measured:
                self.areas_m2[inst.name] = _instance_areas(inst)
            records.append((proto_index[proto.name], forward, slot_of.get(inst.name, blocker), face_base))
        self.face_count = face_count
        self.pack_seconds = time.perf_counter() - t0
        self._pack(prototypes, records)
        self.bvh_seconds = time.perf_counter() - t0 - self.pack_seconds

    def _pack(self, prototypes, records):
        # Top level over the instances' world boxes: a box as a degenerate "triangle" (lo, hi, mid)
        # gives build_bvh exactly that box and its centre.
        boxes = np.array([transformed_box(*prototypes[p].box, m) for p, m, _, _ in records])
        top = build_bvh(np.stack([boxes[:, 0], boxes[:, 1], 0.5 * (boxes[:, 0] + boxes[:, 1])], axis=1))
        top_nodes = pack_nodes(top)
        node_base, tri_base, n_nodes, n_tris = [], [], len(top_nodes), 0
        for p in prototypes:
            node_base.append(n_nodes)
            tri_base.append(n_tris)
            n_nodes += len(p.nodes)
            n_tris += len(p.triangles)
        self.nodes = np.concatenate([top_nodes] + [p.nodes for p in prototypes])
        self.triangles = np.concatenate([p.triangles for p in prototypes])
        self.tri_info = np.concatenate([p.tri_info for p in prototypes])
        self.tri_material = np.concatenate([p.tri_material for p in prototypes])
        out = np.zeros((len(records), RECORD_VEC4S.INSTANCE, 4), dtype=np.float32)
        for row, i in enumerate(top.order):
            p, forward, slot, face_base = records[i]
            inverse = np.linalg.inv(forward)
            out[row, 0:3] = inverse[:3]
            out[row, 3:6] = forward[:3]
            out[row, 6] = np.array([node_base[p], tri_base[p], slot, face_base], dtype=np.int64).astype(
                np.uint32).view(np.float32)
            out[row, 7, 0] = np.sign(np.linalg.det(forward[:3, :3]))
        self.instances = out
        self.instance_count = len(records)
        self.triangle_count = len(self.triangles)
        self.bvh_depth = max(p.depth for p in prototypes)
        self.bvh_width = 2  # prototypes and the top level share the binary node layout
        self.top_depth = top.depth()

    @property
    def ray_offset_m(self) -> float:
        """As PackedGeometry.ray_offset_m: one float32 ulp of the scene size."""
        return 2.0**-23 * self.extent_m


def _instance_areas(inst):
    """(area, per-face-row areas or None) of a placed prototype."""
    scaled = inst.face_areas_m2()
    rows = np.bincount(inst.prototype.face_groups, weights=scaled, minlength=inst.face_result_count) \
        if inst.per_face else None
    return float(scaled.sum()), rows


def _warn_degenerate(name, triangles):
    degenerate = zero_area_faces(triangles)
    if len(degenerate):
        warnings.warn(f"object {name!r}: {len(degenerate)} zero-area face(s) (first: face {int(degenerate[0])}); "
                      "they cannot be hit and absorb nothing", GeometryWarning, stacklevel=3)
