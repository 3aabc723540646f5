"""GreenFlux against a recorded run of Mitsuba 3 and Embree on the paper's complex scene (2000
cubes and a ground, grey R = 0.5, a 1000 W spot): runs everywhere, CI included, where the peers
themselves are not installed (tests/core/test_peers.py runs them live and re-records the reference).

The absorbed total, the ground and the most absorbing cubes must agree within 4 combined σ, and
over all 2001 objects the z-scores must scatter as errors from 16 batches make them: mean z²
about 1.1 (between 1 for normal and 15/13 for Student-t with 15 degrees of freedom, as the two
errors combine), held within 4 standard errors of that mean over the objects.
"""

import numpy as np
import pytest
from scipy import stats

from greenflux.benchmarks import peers
from greenflux.benchmarks.peer_reference import load

PHOTONS = 400_000


@pytest.fixture(scope="module")
def runs(gl_context):
    settings, recorded = load()
    assert [r.engine for r in recorded] == ["mitsuba", "embree"] and all(r.ran for r in recorded)
    assert (settings["batches"], settings["wavelengths"]) == (16, [300, 800, 5])
    ours = peers.measure_engine("greenflux", photons=PHOTONS, seed=11)
    assert ours.objects == recorded[0].objects == recorded[1].objects  # the same scene, object by object
    return [ours] + recorded


def test_totals_agree_with_the_recorded_peers(runs):
    checks = [c for c in peers.comparisons(runs) if c["a"] == "greenflux"]
    assert {c["b"] for c in checks} == {"mitsuba", "embree"} and len(checks) == 8
    for c in checks:
        assert c["agree"], f"{c['what']}: greenflux {c['a_w']:.3f} W vs {c['b']} {c['b_w']:.3f} W, z = {c['z']:+.2f}"


@pytest.mark.parametrize("peer", [1, 2], ids=["mitsuba", "embree"])
def test_every_object_agrees_with_the_recorded_peer(runs, peer):
    ours, theirs = runs[0], runs[peer]
    seen, mean_z2, beyond = peers.object_agreement(ours, theirs)
    assert seen > 1900  # nearly every cube is lit
    nu = 15
    var_t2 = 2 * nu**2 * (nu - 1) / ((nu - 2) ** 2 * (nu - 4))  # the wider of the two cases
    bound = 4.0 * np.sqrt(var_t2 / seen)
    assert 1.0 - bound < mean_z2 < nu / (nu - 2) + bound, (mean_z2, bound)
    # |z| > 4: at most as many as Student-t (15 degrees of freedom, the wider case) makes likely
    expected = seen * 2 * stats.t.sf(4.0, nu)
    assert beyond <= stats.poisson.ppf(0.999, expected), (beyond, expected)
