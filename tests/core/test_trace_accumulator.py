"""The GPU-free half of a trace (gpu/accumulator.py) and the composition of traces (gpu/tracer.py),
with no GL context: integer tallies made up here go in, statistics, the stop rule, progress and the
result come out as the batch-means formulas say; the light-component split gives each part its
seed, photon share, time-limit share and batches as TraceSettings plans them.

Like every test in tests/core, these run with GL contexts refused (conftest.py)."""

import dataclasses

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.settings import TraceSettings, progressive_batch_photons
from greenflux.gpu.accumulator import TraceAccumulator
from greenflux.gpu.contract import BINDING, LEDGER
from greenflux.gpu.packing import UNITS_PER_PHOTON
from greenflux.gpu.tracer import MIN_PART_PHOTONS, split_components
from greenflux.scenes.primitives import grid_plane

LAMP_W = 100.0


def plane_scene(*lamp_names):
    """A black plane under point lamps of LAMP_W each (grey: one spectral channel per lamp spectrum)."""
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 1, 1)
    scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0))
    for i, name in enumerate(lamp_names or ("lamp",)):
        scene.add_lamp(gf.PointLamp((0.2 * i, 0.0, 1.0), power=LAMP_W, name=name))
    return scene


def tallies(acc: TraceAccumulator, absorbed_fraction: float, batch: int) -> dict:
    """A batch's raw tallies as the shader would count them: ``absorbed_fraction`` of the emitted
    units absorbed by the plane, the rest escaped, every photon counted by its lamp."""
    plan = acc.plan
    photons = plan.batch_sizes[batch]
    nc = plan.spectra.n_channels
    assert nc == 1 and plan.spectra.strategy == "grey"
    emitted = photons * UNITS_PER_PHOTON
    absorbed = int(absorbed_fraction * emitted)
    counts = {b: np.zeros(n, dtype=np.uint64) for b, n in plan.tally_sizes.items()}
    counts[BINDING.OBJECT_TALLY][0] = absorbed
    ledger = counts[BINDING.LEDGER_TALLY]
    ledger[LEDGER.ESCAPED * nc] = emitted - absorbed
    ledger[len(LEDGER) * nc] = photons  # the one lamp's photon count
    ledger[-1] = 3 * photons  # ray segments
    return counts


def test_the_accumulator_turns_integer_tallies_into_batch_means_statistics():
    settings = TraceSettings.make(photons=4_000, batches=4, wavelengths=(400, 700, 100))
    fractions = [0.25, 0.27, 0.23, 0.26]
    with TraceAccumulator(plane_scene(), settings) as acc:
        assert not hasattr(acc, "ctx") and acc.device == ""
        for b, f in enumerate(fractions):
            assert not acc.done and acc.progress == pytest.approx(b / 4)
            if b >= 2:
                partial = acc.result(partial=True)
                assert partial.partial and partial.photons == 1_000 * b
            acc.add_batch(tallies(acc, f, b))
        assert acc.done and acc.stop_reason == "photons" and acc.progress == 1.0
        assert acc.segments == 3 * 4_000 and acc.photons_done == 4_000
        res = acc.result()
        with pytest.raises(RuntimeError, match="all batches"):
            acc.add_batch(tallies(acc, 0.25, 0))
    per_batch = LAMP_W / 4 * np.array(fractions)  # W each batch contributes to the total
    assert res.total("plane") == pytest.approx(per_batch.sum(), rel=1e-12)
    stderr = np.sqrt(4 / 3 * np.sum((per_batch - per_batch.mean()) ** 2))
    assert res.total_stderr("plane") == pytest.approx(stderr, rel=1e-9)
    assert res.ledger["emitted"] == pytest.approx(LAMP_W, rel=1e-12)
    assert res.ledger["absorbed"] + res.ledger["escaped"] == pytest.approx(LAMP_W, rel=1e-12)
    assert acc.relative_error() == pytest.approx(stderr / per_batch.sum(), rel=1e-9)
    assert res.stop_reason == "photons" and res.target_met is None and not res.partial


def test_the_accumulator_refuses_tallies_that_do_not_add_up():
    settings = TraceSettings.make(photons=4_000, batches=4, wavelengths=(400, 700, 100))
    acc = TraceAccumulator(plane_scene(), settings)
    with pytest.raises(RuntimeError, match="two batches"):
        acc.result(partial=True)
    open_ledger = tallies(acc, 0.25, 0)
    open_ledger[BINDING.LEDGER_TALLY][LEDGER.ESCAPED] -= np.uint64(10**6)  # power lost on the way
    with pytest.raises(RuntimeError, match="does not close"):
        acc.add_batch(open_ledger)
    lost = tallies(acc, 0.25, 0)
    lost[BINDING.LEDGER_TALLY][len(LEDGER)] -= np.uint64(1)  # a photon not counted
    with pytest.raises(RuntimeError, match="a dispatch did not run"):
        acc.add_batch(lost)
    assert acc.batches_done == 0


def test_a_target_run_stops_at_the_first_check_that_meets_the_target():
    """The stop rule reads the batches so far: with identical batches the error is 0, so the run
    stops at its first check (min_batches) with the target met."""
    settings = TraceSettings.make(photons=2**20, target_error=0.01, target="total", wavelengths=(400, 700, 100))
    acc = gf.TraceJob.merger(plane_scene(), settings)  # the public name of the GPU-free half
    assert isinstance(acc, TraceAccumulator) and settings.batches == 2**20 // progressive_batch_photons(2**20)
    while not acc.done:
        acc.add_batch(tallies(acc, 0.3, acc.batches_done))
    assert acc.batches_done == settings.min_batches == 16 and acc.stop_reason == "target"
    res = acc.result()
    assert res.target_met and res.photons == 16 * progressive_batch_photons(2**20)
    assert res.total("plane") == pytest.approx(0.3 * LAMP_W, rel=1e-12)  # scaled from the photons traced


def test_replacing_settings_plans_their_batches_as_make_does():
    """dataclasses.replace validates and plans anew, so a changed value is as make() gives it."""
    asked = dict(batches=16, target_error=0.02, wavelengths=(300, 800, 25))
    s = TraceSettings.make(photons=2**22, **asked)
    for photons in (2**21, 3_000, 2**30):
        assert dataclasses.replace(s, photons=photons) == TraceSettings.make(photons=photons, **asked)
    assert dataclasses.replace(s, batches_asked=64) == TraceSettings.make(photons=2**22, **{**asked, "batches": 64})
    with pytest.raises(gf.InputError, match="seed"):
        dataclasses.replace(s, seed=-1)
    with pytest.raises(ValueError, match="init=False"):  # planned, not given
        dataclasses.replace(s, batches=3)
    with pytest.raises(TypeError, match="no trace setting named 'photon'"):
        TraceSettings.make(photon=10)
    assert TraceSettings() == TraceSettings.make() and TraceSettings().photons == 10**6


def test_light_components_split_seeds_photons_and_the_time_limit():
    scene = plane_scene("a", "b", "c")
    settings = TraceSettings.make(photons=3_000_000, seed=5, batches=8, target_error=0.05, time_limit=60.0)
    parts = split_components(scene, settings, {"ab": ["a", "b"], "c": ["c"]})
    assert list(parts) == ["ab", "c"]
    assert [lamp.name for lamp in parts["ab"].scene.lamps] == ["a", "b"]
    assert parts["ab"].scene.meshes is scene.meshes and parts["c"].scene.sensors is scene.sensors
    assert [p.share for p in parts.values()] == pytest.approx([2 / 3, 1 / 3])
    ab, c = parts["ab"].settings, parts["c"].settings
    assert (ab.photons, c.photons) == (2_000_000, 1_000_000)
    assert (ab.seed, c.seed) == (5, (5 + 0x9E3779B97F4A7C15) % 2**64)
    assert ab.time_limit == c.time_limit == 30.0 and ab.target_error == 0.05
    assert ab == TraceSettings.make(photons=2_000_000, seed=5, batches=8, target_error=0.05, time_limit=30.0)
    tiny = split_components(scene, dataclasses.replace(settings, photons=100), "lamps")
    assert [p.settings.photons for p in tiny.values()] == [MIN_PART_PHOTONS] * 3
    with pytest.raises(gf.InputError, match="leave out lamp 'c'"):
        split_components(scene, settings, {"ab": ["a", "b"]})
