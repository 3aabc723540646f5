"""Instancing: prototypes placed by affine transforms trace as their copies would, each instance
with its own tallies (per face where asked), mirrored copies keep their sides, and memory grows
with the unique triangles."""

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_solid_angle_sr
from greenflux.scenes.primitives import box, grid_plane, icosphere


def rotation_z(deg):
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def placed(m3, t):
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = m3, t
    return out


def test_instanced_plane_faces_get_the_inverse_square_law(gl):
    """A black 2 × 2 m plane prototype, rotated, scaled and moved by its instance: per face
    absorbed = I Ω of the face in the world, within error."""
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 6, 6)
    scene.add_prototype("tile", v, f, gf.Material("black", reflectance=0.0))
    m = rotation_z(30.0) @ np.diag([1.5, 0.8, 1.0])
    inst = scene.add_instance("tile 1", "tile", placed(m, (0.4, -0.3, 0.0)), per_face=True)
    lamp = scene.add_lamp(gf.PointLamp((0.2, 0.1, 1.5), power=200.0))
    res = gf.trace(scene, photons=300_000, seed=4, batches=32)
    truth = 200.0 / (4 * np.pi) * triangle_solid_angle_sr(inst.triangles, lamp.position)
    got, err = res.total("tile 1", per_face=True), res.total_stderr("tile 1", per_face=True)
    z = (got - truth) / err
    assert np.abs(z).max() < stats.norm.isf(0.001 / (2 * len(z))), np.round(z, 2)
    assert res.areas_m2["tile 1"][0] == pytest.approx(4.0 * 1.5 * 0.8, rel=1e-12)
    assert res.features["HAS_INSTANCES"]


def test_instances_trace_as_their_copies(gl):
    """Twelve rotated, scaled spheres as instances and as plain meshes with the same triangles:
    every object's absorbed power agrees within error; the instanced scene stores one sphere."""
    sv, sf = icosphere(0.3, 2)
    grey = gf.Material("grey", reflectance=0.5, transmittance=0.2)
    rng = np.random.default_rng(1)
    placements = [placed(rotation_z(rng.uniform(0, 360)) * rng.uniform(0.6, 1.4),
                         (rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.3, 1.5))) for _ in range(12)]
    gv, gf_ = grid_plane(6.0, 6.0, 2, 2)
    lamp = gf.SpotLamp((0.0, 0.0, 4.0), (0, 0, -1), half_angle=50.0, power=500.0)
    inst, copies = gf.Scene(), gf.Scene()
    for s in (inst, copies):
        s.add_mesh("floor", gv, gf_, gf.Material("floor", reflectance=0.3))
        s.add_lamp(lamp)
    inst.add_prototype("ball", sv, sf, grey)
    for i, m in enumerate(placements):
        inst.add_instance(f"ball {i}", "ball", m)
        copies.add_mesh(f"ball {i}", sv @ m[:3, :3].T + m[:3, 3], sf, grey)
    a = gf.trace(inst, photons=300_000, seed=2)
    b = gf.trace(copies, photons=300_000, seed=3)
    assert a.objects == b.objects
    for name in a.objects:
        diff = a.total(name) - b.total(name)
        assert abs(diff) < 4.5 * np.hypot(a.total_stderr(name), b.total_stderr(name)), name
    assert a.memory["triangles"] < b.memory["triangles"] / 6  # 2 + 320 stored vs 2 + 12 × 320
    assert a.ledger_residual() < 1e-12


def test_mirrored_instance_keeps_its_front_side(gl):
    """A one-sided material (front black, back white) mirrored by its instance (scale z by -1):
    the front stays the side the transformed prototype normal points to."""
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 1, 1)  # normal +z
    one_sided = gf.Material("one-sided", reflectance=0.0, reflectance_back=1.0)
    scene.add_prototype("p", v, f, one_sided)
    scene.add_instance("flipped", "p", placed(np.diag([1.0, 1.0, -1.0]), (0, 0, 0)))  # front now faces -z
    scene.add_lamp(gf.SunLamp((0, 0, -1), 100.0))
    res = gf.trace(scene, photons=20_000, seed=1)
    # Light from above meets the back (white): nothing absorbed, all reflected away.
    assert res.total("flipped") == 0.0 and res.ledger["escaped"] == pytest.approx(res.ledger["emitted"])


def test_instance_errors():
    scene = gf.Scene()
    v, f = box()
    scene.add_prototype("b", v, f, gf.Material("m"))
    with pytest.raises(gf.InputError, match="no prototype named 'c'"):
        scene.add_instance("x", "c", np.eye(4))
    with pytest.raises(gf.InputError, match="singular"):
        scene.add_instance("x", "b", np.diag([1.0, 0.0, 1.0, 1.0]))
    with pytest.raises(gf.InputError, match="affine"):
        scene.add_instance("x", "b", np.ones((4, 4)))
    scene.add_instance("x", "b", np.eye(4))
    with pytest.raises(gf.InputError, match="already in the scene"):
        scene.add_instance("x", "b", np.eye(4))
