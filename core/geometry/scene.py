"""The scene a trace sees: named triangle meshes with materials, and lamps. Metres, world space."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..light.lamps import Lamp
from ..optics.material import Material

if TYPE_CHECKING:
    from .sensor import Sensor


def checked_geometry(name, vertices, faces, what="mesh"):
    """(float64 vertices (n, 3), int64 faces (m, 3)) after the checks every object gets; errors
    name the object and the vertex or face."""
    if not isinstance(name, str) or not name:
        raise InputError(f"{what} name must be a non-empty string, got {name!r}")
    v = np.asarray(vertices)
    if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 3:
        raise InputError(f"object {name!r}: vertices must have shape (n>=3, 3), got {v.shape}")
    if not np.issubdtype(v.dtype, np.number):
        raise InputError(f"object {name!r}: vertices must be numbers, got dtype {v.dtype}")
    v = v.astype(np.float64)
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"object {name!r}: vertex {i} is not finite: {tuple(v[i].tolist())} "
                         f"({int(bad.sum())} such vertices)")
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] < 1:
        raise InputError(f"object {name!r}: faces must have shape (m>=1, 3), got {f.shape}")
    if not np.issubdtype(f.dtype, np.integer):
        if not np.issubdtype(f.dtype, np.floating) or not np.all(f == np.round(f)):
            raise InputError(f"object {name!r}: faces must hold integer vertex indices")
    f = f.astype(np.int64)
    out = (f < 0) | (f >= len(v))
    if out.any():
        i = int(np.flatnonzero(out.any(axis=1))[0])
        raise InputError(f"object {name!r}: face {i} refers to vertex {tuple(f[i].tolist())} "
                         f"outside 0..{len(v) - 1}")
    return v, f


class Mesh:
    """A named triangle mesh with a material, or several (``material`` a sequence and
    ``face_materials`` the index of each face's material in it, as Blender's material slots).

    ``per_face`` keeps absorbed power per face (memory: faces × buckets × 8 bytes on the GPU);
    otherwise only the object's total is tallied. ``face_groups`` (an index per triangle) tallies
    triangles together, e.g. the triangles of one Blender polygon: per-face results then have one
    row per group (0 .. max index), with their exact joint error. ``measured=False`` makes a blocker:
    it absorbs and scatters light, but gets no tallies of its own (all blockers share one, so the
    ledger still closes), and the result has no figures for it.
    """

    def __init__(self, name, vertices, faces, material, per_face=False, face_materials=None, face_groups=None,
                 measured=True):
        v, f = checked_geometry(name, vertices, faces)
        self.name, self.vertices, self.faces = name, v, f
        materials = [material] if isinstance(material, Material) else list(material) \
            if isinstance(material, (list, tuple)) else [material]
        for m in materials:
            if not isinstance(m, Material):
                raise InputError(f"object {name!r}: material must be a greenflux.Material (or a list of them), "
                                 f"got {type(m).__name__}")
        if not materials:
            raise InputError(f"object {name!r}: give at least one material")
        if face_materials is None:
            if len(materials) > 1:
                raise InputError(f"object {name!r}: several materials need face_materials (an index per face)")
            face_materials = np.zeros(len(f), dtype=np.int64)
        fm = np.asarray(face_materials)
        if fm.shape != (len(f),) or not np.issubdtype(fm.dtype, np.integer) or fm.min() < 0 \
                or fm.max() >= len(materials):
            raise InputError(f"object {name!r}: face_materials must be {len(f)} integers in 0..{len(materials) - 1}")
        self.materials, self.face_materials = materials, fm.astype(np.int64)
        self.per_face = bool(per_face)
        self.measured = bool(measured)
        if self.per_face and not self.measured:
            raise InputError(f"object {name!r}: per_face needs measured=True")
        if face_groups is None:
            self.face_groups = np.arange(len(f), dtype=np.int64)
        else:
            g = np.asarray(face_groups)
            if g.shape != (len(f),) or not np.issubdtype(g.dtype, np.integer) or (len(g) and g.min() < 0):
                raise InputError(f"object {name!r}: face_groups must be {len(f)} integers >= 0 (a group per face)")
            self.face_groups = g.astype(np.int64)

    @property
    def face_result_count(self) -> int:
        """Rows of the per-face results: faces, or face groups when ``face_groups`` was given."""
        return int(self.face_groups.max()) + 1 if len(self.face_groups) else 0

    @property
    def material(self) -> Material:
        """The material of the first face (the only one of a single-material mesh)."""
        return self.materials[int(self.face_materials[0])]

    @material.setter
    def material(self, material: Material):
        """Give every face ``material``."""
        if not isinstance(material, Material):
            raise InputError(f"object {self.name!r}: material must be a greenflux.Material")
        self.materials, self.face_materials = [material], np.zeros(len(self.faces), dtype=np.int64)

    @property
    def triangles(self) -> np.ndarray:
        """(m, 3, 3) vertex coordinates of each face, m."""
        return self.vertices[self.faces]

    def face_areas_m2(self) -> np.ndarray:
        t = self.triangles
        return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)

    def __repr__(self):
        names = ", ".join(m.name for m in self.materials)
        return f"Mesh({self.name!r}, {len(self.faces)} faces, [{names}], per_face={self.per_face})"


class Scene:
    """Meshes and lamps to trace. ``add_mesh`` and ``add_lamp`` validate as they go."""

    def __init__(self):
        self.meshes: list[Mesh] = []
        self.lamps: list[Lamp] = []
        self.sensors: list[Sensor] = []
        self.prototypes: dict[str, Mesh] = {}
        self.instances: list = []
        self._names: set[str] = set()

    def add_mesh(self, name, vertices, faces, material, per_face=False, face_materials=None,
                 face_groups=None, measured=True) -> Mesh:
        if name in self._names:
            raise InputError(f"object {name!r} is already in the scene: names must be unique")
        mesh = Mesh(name, vertices, faces, material, per_face, face_materials, face_groups, measured)
        self.meshes.append(mesh)
        self._names.add(name)
        return mesh

    def add_sensor(self, name, vertices, faces, two_sided=False, cells=None) -> "Sensor":
        """A virtual light meter: each face is a cell that records the light crossing it without
        blocking it (see core/geometry/sensor.py). ``two_sided=False`` counts light arriving on the front
        (the side the face normal points to), as a cosine-corrected PAR sensor facing that way;
        ``cells`` groups faces into cells (see ``greenflux.core.geometry.sensor.sensor_grid``)."""
        from .sensor import Sensor
        if name in self._names:
            raise InputError(f"sensor {name!r}: an object of that name is already in the scene: names must be unique")
        sensor = Sensor(name, vertices, faces, two_sided, cells)
        self.sensors.append(sensor)
        self._names.add(name)
        return sensor

    def add_prototype(self, name, vertices, faces, material, face_materials=None, face_groups=None) -> Mesh:
        """A shared mesh in its own frame, traced only where instances place it (core/geometry/instances.py)."""
        if name in self.prototypes:
            raise InputError(f"prototype {name!r} is already in the scene: names must be unique")
        mesh = Mesh(name, vertices, faces, material, per_face=True, face_materials=face_materials,
                    face_groups=face_groups)
        self.prototypes[name] = mesh
        return mesh

    def add_instance(self, name, prototype, transform, per_face=False, measured=True):
        """Place prototype ``prototype`` (its name) with ``transform`` (4 × 4 affine, world = M ·
        local): an object of its own in the results, per face with ``per_face``."""
        from .instances import Instance
        if name in self._names:
            raise InputError(f"instance {name!r}: an object of that name is already in the scene: names must be unique")
        if prototype not in self.prototypes:
            raise InputError(f"instance {name!r}: no prototype named {prototype!r} "
                             f"(prototypes: {', '.join(map(repr, self.prototypes)) or 'none'})")
        inst = Instance(name, self.prototypes[prototype], transform, per_face, measured)
        self.instances.append(inst)
        self._names.add(name)
        return inst

    def with_lamps(self, lamps) -> "Scene":
        """The same geometry, sensors and instances (shared, not copied) lit by ``lamps`` only."""
        sub = Scene()
        sub.meshes, sub.sensors, sub.prototypes, sub.instances = self.meshes, self.sensors, self.prototypes, self.instances
        sub._names = self._names
        for lamp in lamps:
            sub.add_lamp(lamp)
        return sub

    @property
    def tallied_objects(self) -> list:
        """Meshes, then instances: the objects that get tally rows, in result order."""
        return self.meshes + self.instances

    def add_lamp(self, lamp: Lamp) -> Lamp:
        if not isinstance(lamp, Lamp):
            raise InputError(f"add_lamp takes a greenflux lamp, got {type(lamp).__name__}")
        self.lamps.append(lamp)
        return lamp

    def mesh(self, name) -> Mesh:
        for m in self.meshes:
            if m.name == name:
                return m
        raise KeyError(f"no object named {name!r} in the scene")

    @property
    def triangle_count(self) -> int:
        """Triangles in the world, every instance counted."""
        return sum(len(m.faces) for m in self.meshes) + sum(len(i.prototype.faces) for i in self.instances)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds of all mesh and sensor vertices actually used by faces, m."""
        objects = self.meshes + self.sensors
        boxes = [(m.vertices[np.unique(m.faces)].min(axis=0), m.vertices[np.unique(m.faces)].max(axis=0))
                 for m in objects] + [i.bounds() for i in self.instances]
        return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)

    def check_traceable(self):
        """Raise InputError unless the scene has geometry and a lamp with power."""
        if not self.meshes and not self.instances:
            raise InputError("the scene is empty: add at least one mesh before tracing")
        if not self.lamps:
            raise InputError("the scene has no lamps: add a lamp before tracing")

    def __repr__(self):
        sensors = f", {len(self.sensors)} sensors" if self.sensors else ""
        return f"Scene({len(self.meshes)} meshes, {self.triangle_count} faces, {len(self.lamps)} lamps{sensors})"
