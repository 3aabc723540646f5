"""Property test: for random scenes, lamps, materials and settings the energy ledger closes
per bucket and the shader's integer accounting never loses or invents power."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import greenflux as gf

LAMPS = [
    lambda: gf.PointLamp((0.1, 0.2, 0.3), power=10.0),
    lambda: gf.SpotLamp((0.0, 0.0, 1.5), (0.2, 0.0, -1.0), 35.0, power=10.0, soft_edge=10.0),
    lambda: gf.SunLamp((0.3, 0.1, -1.0), irradiance=50.0),
    lambda: gf.AreaLamp((0.0, 0.0, 1.2), (0.0, 0.0, -1.0), power=10.0, size=(0.5, 0.3)),
    lambda: gf.AreaLamp((0.0, 0.0, 1.2), (0.0, 0.0, -1.0), power=10.0, radius=0.2),
]


@st.composite
def materials(draw, name):
    nm = np.linspace(300.0, 800.0, 6)
    if draw(st.booleans()):
        r = draw(st.floats(0.0, 0.95))
        return gf.Material(name, reflectance=r, transmittance=draw(st.floats(0.0, 1.0 - r)))
    r = np.array(draw(st.lists(st.floats(0.0, 0.6), min_size=6, max_size=6)))
    t = np.array(draw(st.lists(st.floats(0.0, 0.4), min_size=6, max_size=6)))
    return gf.Material(name, reflectance=gf.Spectrum(nm, r), transmittance=gf.Spectrum(nm, t),
                       reflectance_back=draw(st.floats(0.0, 0.5)))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**32), lamp=st.sampled_from(range(len(LAMPS))), data=st.data(),
       spectral=st.sampled_from(["auto", "full", "sampled"]), cut=st.sampled_from(["none", "min_power", "roulette"]))
def test_ledger_closes_for_random_scenes(gl, seed, lamp, data, spectral, cut):
    rng = np.random.default_rng(seed)
    scene = gf.Scene()
    for i in range(3):
        centres = rng.uniform(-1, 1, size=(20, 1, 3))
        tris = centres + rng.normal(0, 0.3, size=(20, 3, 3))
        scene.add_mesh(f"soup{i}", tris.reshape(-1, 3), np.arange(60).reshape(20, 3),
                       data.draw(materials(f"m{i}")), per_face=bool(i % 2))
    scene.add_lamp(LAMPS[lamp]())
    kwargs = {"min_power": 0.05} if cut == "min_power" else {"roulette": 0.05} if cut == "roulette" else {}
    res = gf.trace(scene, photons=3_000, seed=seed, max_depth=8, wavelengths=(300, 800, 25), spectral=spectral,
                   **kwargs)
    assert res.ledger_residual() < 1e-12
    spectral_terms = np.array([res.ledger_spectral[t] for t in res.ledger_spectral])
    emitted, rest = spectral_terms[0], spectral_terms[1:].sum(axis=0)
    assert np.all(np.abs(emitted - rest) <= 1e-12 * emitted.sum() + 1e-15)
    absorbed = sum(res.total(n) for n in res.objects)
    assert abs(absorbed - res.ledger["absorbed"]) <= 1e-12 * res.ledger["emitted"]
    for name in ("soup1",):
        np.testing.assert_allclose(res.absorbed(name, per_face=True).sum(axis=0), res.absorbed(name), rtol=1e-12,
                                   atol=1e-15)
