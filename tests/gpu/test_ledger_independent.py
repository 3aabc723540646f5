"""The energy ledger against quantities it is not built from, and its closure check at its
threshold.

The ledger's absorbed term is the sum of the objects' tallies, so comparing the two checks
nothing. Here the power that left is measured apart: a sensor box enclosing the whole scene,
facing inwards, records every photon that crosses it on its way out, through the sensor
traversal and tally (binding 13), not the escape tally. Emitted minus what crossed it minus the
cuts must then be what the objects absorbed, photon for photon. And with a black plane under a
point lamp, what escapes is also known exactly: the power outside the plane's solid angle.
"""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_solid_angle_sr
from greenflux.gpu.ledger_closure import check_closure as _check_closure
from greenflux.scenes.primitives import box, grid_plane


def enclosed_scene():
    """A grey floor and a translucent box lit by a point lamp, all inside an inward-facing sensor box."""
    scene = gf.Scene()
    v, f = grid_plane(3.0, 3.0, 4, 4)
    scene.add_mesh("floor", v, f, gf.Material("soil", reflectance=0.4), per_face=True)
    bv, bf = box((0.6, 0.6, 0.6), centre=(0.3, -0.2, 0.5))
    scene.add_mesh("crate", bv, bf, gf.Material("leafy", reflectance=0.3, transmittance=0.2))
    sv, sf = box((5.0, 5.0, 5.0), centre=(0.0, 0.0, 1.0), inward=True)
    scene.add_sensor("enclosure", sv, sf)  # one-sided: light arriving on its (inner) face
    scene.add_lamp(gf.PointLamp((-0.4, 0.3, 1.6), power=250.0))
    return scene


@pytest.mark.parametrize("max_depth", [1, 50])
def test_absorbed_is_emitted_less_what_crossed_the_enclosure_and_the_cuts(gl, max_depth):
    # photon for photon: the enclosure counts the photons that cross it (not shadow rays' estimate)
    res = gf.trace(enclosed_scene(), photons=200_000, seed=4, max_depth=max_depth, sensor_direct="photons")
    ledger = res.ledger
    left_w = float(res.incident_w("enclosure", per_face=False).sum())
    # every photon that escaped crossed the enclosure once, outwards; none that stayed did
    assert left_w == pytest.approx(ledger["escaped"], rel=1e-9)
    absorbed_w = ledger["emitted"] - left_w - ledger["cut_depth"] - ledger["cut_power"] \
        - ledger["lost_roulette"] - ledger["lost_reweight"]
    assert res.total("floor") + res.total("crate") == pytest.approx(absorbed_w, rel=1e-9)
    assert ledger["absorbed"] == pytest.approx(absorbed_w, rel=1e-9)
    assert ledger["emitted"] == pytest.approx(250.0, rel=1e-12)
    if max_depth == 1:
        assert ledger["cut_depth"] > 0.01 * ledger["emitted"]  # the cuts are really in play
    else:
        assert ledger["cut_depth"] < 1e-9 * ledger["emitted"]
    # the default, the direct part by shadow rays (gpu/sensor_direct.py): the same escape within error
    rays = gf.trace(enclosed_scene(), photons=200_000, seed=5, max_depth=max_depth)
    assert rays.features["SENSOR_DIRECT_RAYS"]
    got_w = float(rays.incident_w("enclosure", per_face=False).sum())
    se_w = np.hypot(float(rays.stderr("enclosure").sum()), res.ledger_stderr["escaped"])
    assert abs(got_w - ledger["escaped"]) < 4.0 * se_w


def test_a_black_plane_lets_escape_what_lies_outside_its_solid_angle(gl):
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 2, 2)
    scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0))
    at = np.array([0.2, 0.1, 1.2])
    scene.add_lamp(gf.PointLamp(at, power=100.0))
    res = gf.trace(scene, photons=300_000, seed=8)
    escaped_w = 100.0 * (1.0 - triangle_solid_angle_sr(v[f], at).sum() / (4 * np.pi))
    z = (res.ledger["escaped"] - escaped_w) / res.ledger_stderr["escaped"]
    assert abs(z) < 4.0, z
    assert res.ledger["absorbed"] + res.ledger["escaped"] == pytest.approx(100.0, rel=1e-12)


def _terms(emitted_units, residual_units):
    """Ledger terms (emitted, absorbed, escaped, cuts...) of one channel whose other terms fall
    ``residual_units`` short of the emitted units (exact in float64: half of a power of two, and
    a residual in whole steps of its spacing)."""
    absorbed = emitted_units / 2
    escaped = emitted_units / 2 - residual_units
    assert emitted_units - (absorbed + escaped) == residual_units
    return np.array([[emitted_units], [absorbed], [escaped], [0.0], [0.0], [0.0], [0.0]], dtype=np.float64)


@pytest.mark.parametrize("emitted", [2.0**20, 2.0**58])
def test_the_closure_check_stops_a_batch_just_past_its_threshold(emitted):
    """The threshold is 1e-12 of the emitted units plus 64 units (float64 rounding of sums of
    up to 2^58 units): at it a batch passes, a tenth above it the batch is refused."""
    step = np.spacing(emitted / 2)  # residuals the float64 sums can hold exactly
    threshold = 1e-12 * emitted + 64.0
    _check_closure(_terms(emitted, np.floor(threshold / step) * step), 1000)
    with pytest.raises(RuntimeError, match="does not close"):
        _check_closure(_terms(emitted, np.ceil(1.1 * threshold / step) * step), 1000)
    with pytest.raises(RuntimeError, match="does not close"):  # a check loosened to 1e-3 would pass this
        _check_closure(_terms(emitted, np.ceil((1e-9 * emitted + 128.0) / step) * step), 1000)
