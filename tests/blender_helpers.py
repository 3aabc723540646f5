"""Small scenes for the Blender tests of luminaires, daylight, sensors and leaves (bpy.data API only).

Photometric files are written by the tests from analytic distributions (core.light.ies.write_ies), so
no test needs data from outside the repository.
"""

import numpy as np

from batch_statistics import chi2_bounds, chi2_statistic, max_abs_z_bound
from greenflux.core.light.ies import write_ies
from greenflux.core.light.photometry import Photometry

C_DEG = np.arange(0.0, 360.1, 15.0)
GAMMA_DEG = np.arange(0.0, 180.1, 5.0)


def towards_c0(c_deg, gamma_deg):
    """An asymmetric distribution, cd: downward, twice as bright towards C0 as towards C180."""
    c, g = np.radians(c_deg), np.radians(gamma_deg)
    return 1000.0 * np.clip(np.cos(g), 0.0, None) * (1.5 + 0.5 * np.cos(c) * np.sin(g))


def photometry(f=towards_c0, name="test luminaire"):
    cc, gg = np.meshgrid(C_DEG, GAMMA_DEG, indexing="ij")
    return Photometry.from_table(C_DEG, GAMMA_DEG, f(cc, gg), name=name)


def ies_file(tmp_path, name="fixture.ies", f=towards_c0):
    path = tmp_path / name
    write_ies(path, photometry(f))
    return path


def grid_mesh(bpy, name, n=8, size=4.0, z=0.0, flip=False):
    """An n × n grid of quads, size × size m, centred at the origin at height z, normals up (down
    with ``flip``); returns (mesh, vertices, faces)."""
    xs = np.linspace(-size / 2, size / 2, n + 1)
    vertices = [(x, y, z) for y in xs for x in xs]
    faces = [(j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i)
             for j in range(n) for i in range(n)]
    if flip:
        faces = [tuple(reversed(f)) for f in faces]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices, [], faces)
    return mesh, np.array(vertices), np.array(faces)


def add_object(bpy, name, data):
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def black_plane(bpy, name="Ground", n=8, size=4.0, z=0.0, measure="FACE"):
    mesh, vertices, faces = grid_mesh(bpy, name, n, size, z)
    black = bpy.data.materials.get("black") or bpy.data.materials.new("black")
    black.greenflux.reflectance = black.greenflux.transmittance = 0.0
    mesh.materials.append(black)
    obj = add_object(bpy, name, mesh)
    obj.greenflux.measure = measure
    return obj, vertices, faces


def sensor_plane(bpy, name="Sensor", n=4, size=2.0, z=0.5, two_sided=False):
    mesh, vertices, faces = grid_mesh(bpy, name, n, size, z)
    obj = add_object(bpy, name, mesh)
    obj.greenflux.measure = "SENSOR"
    obj.greenflux.sensor_two_sided = two_sided
    return obj, vertices, faces


def light(bpy, name="Lamp", kind="POINT", location=(0.0, 0.0, 2.0), rotation=(0.0, 0.0, 0.0)):
    data = bpy.data.lights.new(name, kind)
    obj = add_object(bpy, name, data)
    obj.location, obj.rotation_euler = location, rotation
    return obj


def face_attribute(mesh, name):
    attr = mesh.attributes[name]
    assert (attr.domain, attr.data_type) == ("FACE", "FLOAT"), name
    values = np.empty(len(mesh.polygons), dtype=np.float32)
    attr.data.foreach_get("value", values)
    return values.astype(np.float64)


def polygon_areas(mesh):
    area = np.empty(len(mesh.polygons))
    mesh.polygons.foreach_get("area", area)
    return area


def scene_state(bpy):
    """What a failed trace must leave as it was: every scene's stored result, every mesh's
    GreenFlux attributes, the images and the objects' custom properties."""
    meshes = {m.name: {a.name: face_attribute(m, a.name).tolist() for a in m.attributes
                       if a.name.startswith("greenflux") and a.domain == "FACE" and a.data_type == "FLOAT"}
              for m in bpy.data.meshes}
    return {"results": [s.greenflux.result_json for s in bpy.data.scenes], "meshes": meshes,
            "images": sorted(i.name for i in bpy.data.images),
            "objects": {o.name: sorted(o.keys()) for o in bpy.data.objects}}


class OperatorSelf:
    """``self`` for calling an operator's ``execute`` directly (bpy.ops hides its return value
    behind a RuntimeError when it reports an error): records reports, binds the class's methods."""

    def __init__(self, cls):
        self._cls, self.reports = cls, []

    def report(self, kinds, text):
        self.reports.append((set(kinds), text))

    def __getattr__(self, name):
        if not hasattr(self._cls, name) and hasattr(self._cls, "bl_idname"):  # an operator property: its default
            import bpy
            category, _, op = self._cls.bl_idname.partition(".")
            return getattr(getattr(bpy.ops, category), op).get_rna_type().properties[name].default
        attr = getattr(self._cls, name)
        return attr.__get__(self) if callable(attr) and not isinstance(attr, type) else attr


def assert_calibrated(measured, stderr, expected, batches, alpha=0.002, independent=True):
    """Student-t z-scores (batches - 1 degrees of freedom): the largest within its Bonferroni
    bound and, for ``independent`` figures (faces, cells; not the buckets of one spectrum, which
    the same photons carry), Σ z² within its scaled chi-square interval (tests/batch_statistics.py)."""
    measured, stderr, expected = (np.asarray(x, dtype=np.float64) for x in (measured, stderr, expected))
    z = (measured - expected) / stderr
    assert np.abs(z).max() < max_abs_z_bound(len(z), batches, alpha), f"worst |z| = {np.abs(z).max():.2f}"
    if independent and len(z) > 1:
        lo, hi = chi2_bounds(len(z), batches, alpha)
        assert lo < chi2_statistic(measured, stderr, expected) < hi, (lo, float(np.sum(z * z)), hi)
