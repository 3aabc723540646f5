"""`bench-peers`: GreenFlux, Mitsuba 3 and Embree trace the same photons' fate on the paper's complex scene.

A quick run (2e4 photons each) checks that the three absorbed totals, and the ground's, agree
within 4 combined σ, and that the engines count the same segments per photon. Times are never
asserted. The peers are optional benchmark dependencies (requirements-bench.txt, not in CI's
requirements.txt): without them this module is skipped, the one skip of that kind; CI compares
GreenFlux with their recorded run instead (tests/gpu/test_peer_reference.py), which a test here
records afresh and checks against the stored one.
"""

import pytest

pytest.importorskip("mitsuba", reason="optional peer for bench-peers: pip install -r requirements-bench.txt")
pytest.importorskip("drjit", reason="optional peer for bench-peers: pip install -r requirements-bench.txt")
pytest.importorskip("embreex", reason="optional peer for bench-peers: pip install -r requirements-bench.txt")

from greenflux.benchmarks import peers  # noqa: E402


@pytest.fixture(scope="module")
def quick_runs():
    return peers.measure(photons=peers.QUICK_PHOTONS, seed=3)


def test_every_engine_ran(quick_runs):
    assert [r.engine for r in quick_runs] == list(peers.ENGINES)
    for r in quick_runs:
        assert r.ran, f"{r.engine}: {r.error}"
        assert r.photons == peers.QUICK_PHOTONS and len(r.objects) == 2001


def test_absorbed_totals_agree_within_error(quick_runs):
    checks = peers.comparisons(quick_runs)
    assert {(c["a"], c["b"]) for c in checks} == {("greenflux", "mitsuba"), ("greenflux", "embree"),
                                                  ("mitsuba", "embree")}
    for c in checks:
        assert c["sigma_w"] > 0
        assert c["agree"], f"{c['what']}: {c['a']} {c['a_w']:.3f} W vs {c['b']} {c['b_w']:.3f} W, z = {c['z']:+.2f}"


def test_same_segments_per_photon(quick_runs):
    # ~3.1 segments a photon; the per-photon count has a standard deviation below 3, so 2e4 photons
    # pin the mean to about 0.02: 0.1 apart would be a different tracer, not chance.
    per_photon = [r.segments / r.photons for r in quick_runs]
    assert max(per_photon) - min(per_photon) < 0.1, per_photon


def test_report_names_every_engine(quick_runs):
    text = peers.report(quick_runs)
    for title in peers.TITLES.values():
        assert title in text
    assert "absorbed totals agree within error: yes" in text


def test_an_engine_that_cannot_run_says_why():
    runs = [peers.EngineRun("greenflux", error="RuntimeError: no GL context"),
            peers.EngineRun("mitsuba", error="not installed (No module named 'mitsuba')")]
    text = peers.report(runs)
    assert "DID NOT RUN: RuntimeError: no GL context" in text
    assert "DID NOT RUN: not installed" in text
    assert peers.comparisons(runs) == []


def test_a_fresh_recording_agrees_with_the_stored_reference(tmp_path):
    """``python -m greenflux.benchmarks.peer_reference`` re-records tests/data/peer_reference.json;
    a fresh recording (another seed, fewer photons) must agree with the stored one."""
    from greenflux.benchmarks import peer_reference

    fresh = peer_reference.record(tmp_path / "reference.json", photons=200_000, seed=peer_reference.SEED + 1)
    assert [r["engine"] for r in fresh["runs"]] == list(peer_reference.PEERS)
    _, stored = peer_reference.load()
    _, again = peer_reference.load(tmp_path / "reference.json")
    for new, old in zip(again, stored):
        new.engine += " (fresh)"
        for c in peers.comparisons([new, old]):
            assert c["agree"], f"{c['what']}: {c['a']} {c['a_w']:.3f} W vs {c['b']} {c['b_w']:.3f} W, z = {c['z']:+.2f}"
