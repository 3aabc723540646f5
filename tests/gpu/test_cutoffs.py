"""Minimum-power cut, Russian roulette and depth cut in a closed grey sphere (analytic).

With reflectance R every photon carries R^k of its power after k interactions, so a minimum
power m cuts each photon after the first k with R^k < m: absorbed = P (1 - R^k) and
cut_power = P R^k, exactly. Roulette is unbiased: the sphere absorbs P (1 - R^D) on average and
the net power lost to roulette averages to zero.
"""

import math

import pytest

import greenflux as gf
from greenflux.gpu.packing import PackedGeometry, SpectralTables
from greenflux.gpu.trace_plan import _defines
from greenflux.core.settings import TraceSettings
from greenflux.scenes.primitives import icosphere

P_W = 100.0


def grey_sphere(reflectance):
    scene = gf.Scene()
    v, f = icosphere(1.0, 2, inward=True)
    scene.add_mesh("sphere", v, f, gf.Material("wall", reflectance=reflectance))
    scene.add_lamp(gf.PointLamp((0.1, 0.0, 0.0), power=P_W))
    return scene


def test_minimum_power_cut_is_exact(gl):
    res = gf.trace(grey_sphere(0.5), photons=20_000, seed=1, max_depth=100, min_power=0.1)
    k = math.ceil(math.log(0.1) / math.log(0.5))  # first k with 0.5^k < 0.1: k = 4
    assert res.ledger["cut_power"] == pytest.approx(P_W * 0.5**k, rel=1e-6)
    assert res.ledger["absorbed"] == pytest.approx(P_W * (1 - 0.5**k), rel=1e-6)
    assert res.ledger["cut_depth"] == 0.0 and res.ledger_residual() < 1e-12


@pytest.mark.parametrize("spectral", ["auto", "full"])
def test_roulette_is_unbiased(gl, spectral):
    R, D = 0.7, 60
    res = gf.trace(grey_sphere(R), photons=100_000, seed=2, max_depth=D, roulette=0.05, spectral=spectral,
                   wavelengths=(400, 700, 50))
    expected = P_W * (1 - R**D)
    assert abs(res.ledger["absorbed"] - expected) < 4 * res.ledger_stderr["absorbed"]
    assert abs(res.ledger["lost_roulette"]) < 4 * res.ledger_stderr["lost_roulette"]
    assert res.ledger_stderr["lost_roulette"] > 0  # roulette did play
    assert res.ledger_residual() < 1e-12


def test_depth_cut_leaves_the_rest(gl):
    res = gf.trace(grey_sphere(0.8), photons=10_000, seed=3, max_depth=3)
    assert res.ledger["cut_depth"] == pytest.approx(P_W * 0.8**3, rel=1e-6)


def test_shaders_are_specialised_to_the_scene():
    scene = grey_sphere(0.5)
    settings = TraceSettings.make(photons=100)
    geometry = PackedGeometry(scene)
    spectra = SpectralTables(scene, settings.wavelengths, "auto", geometry.bounds, geometry.materials)
    d = _defines(scene, geometry, spectra, settings)
    assert d["N_CHANNELS"] == 1 and not d["SPECTRAL_FULL"] and not d["HAS_TRANSMISSION"]
    assert d["HAS_POINT"] and not (d["HAS_SPOT"] or d["HAS_SUN"] or d["HAS_RECT"] or d["HAS_DISC"])
    assert not d["HAS_FACE_TALLY"] and not d["USE_ROULETTE"]
    assert d["STACK_SIZE"] >= geometry.bvh_depth


def test_huge_runs_use_batches_small_enough_for_64_bit_tallies():
    s = TraceSettings.make(photons=10**10)
    assert s.batches >= 10**10 // 2**26 and max(s.batch_sizes()) <= 2**26


def test_blockers_share_one_tally_and_keep_the_ledger_closed(gl):
    """Objects traced with measured=False still absorb and cast shadows, but have no tallies of
    their own: 49 of 50 cubes as blockers use one object slot, and the ledger still closes."""
    from greenflux.scenes.paper import complex_scene

    measured = complex_scene(cubes=49, seed=3)
    blocked = gf.Scene()
    for i, mesh in enumerate(measured.meshes):
        blocked.add_mesh(mesh.name, mesh.vertices, mesh.faces, mesh.material, measured=(i == 0))
    blocked.add_lamp(measured.lamps[0])
    a = gf.trace(measured, photons=20_000, seed=5)
    b = gf.trace(blocked, photons=20_000, seed=5)
    assert b.objects == ["ground"] and b.blockers[0] == "cube0000"
    assert b.memory["object_tallies"] * 25 == a.memory["object_tallies"]  # 2 slots instead of 50
    # Same photons: the ground is unchanged and the blockers' shared row is the cubes' sum.
    assert b.total("ground") == a.total("ground")
    assert b.absorbed_by_blockers() == pytest.approx(sum(a.total(n) for n in a.objects if n != "ground"), rel=1e-12)
    assert b.ledger == a.ledger and b.ledger_residual() < 1e-12
    with pytest.raises(KeyError, match="blocker"):
        b.total("cube0001")
