"""Runs split across processes merge bit for bit: batch ranges, Dask workers, sweeps.

One LocalCluster of two worker processes (one thread each, each with its own headless GL context)
serves the whole module."""

import datetime as dt
import pickle
import random

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.errors import InputError
from greenflux.core.geometry.sensor import sensor_grid
from greenflux.core.sweep.sweep_file import parse_sweep, read_sweep
from greenflux.gpu.accumulator import TraceAccumulator
from greenflux.gpu.batch_range import merge_batches, split_batches, trace_batches
from greenflux.gpu.distributed import trace_distributed
from greenflux.scenes.paper import complex_scene
from greenflux.scenes.primitives import box, grid_plane
from greenflux.scenes.sweep_cases import greenhouse_case, lamp_layout
from greenflux.apps.sweep import run_sweep

MARCH_NOON = dt.datetime(2024, 3, 20, 12, 0, tzinfo=dt.timezone(dt.timedelta(hours=1)))


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as c:
        c.wait_for_workers(2)
        yield c


def grey_scene():
    """Grey cubes over a ground, measured per face, and a sensor grid above them (auto: grey channels)."""
    scene = complex_scene(cubes=40, seed=5, per_face=True)
    scene.add_sensor("grid", *sensor_grid(4.0, 4.0, 4, 4, height_m=5.5))
    return scene


def spectral_scene():
    """PROSPECT lettuce under photometric LED presets, sun and sky: full-spectrum photons."""
    return greenhouse_case("led_red_blue_toplight", spacing_m=2.0, crop="lettuce", when=MARCH_NOON)


def instanced_scene():
    """A ground and three instances of one spectral cube prototype (one measured per face)."""
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 2, 2)
    scene.add_mesh("ground", v, f, gf.Material("ground", reflectance=0.3), per_face=True)
    v, f = box((0.3, 0.3, 0.3))
    scene.add_prototype("cube", v, f, gf.Material("cube", reflectance=gf.Spectrum([300, 800], [0.2, 0.6])))
    for i, x in enumerate((-1.0, 0.0, 1.0)):
        m = np.eye(4)
        m[:3, 3] = (x, 0.0, 0.5)
        scene.add_instance(f"cube {i}", "cube", m, per_face=i == 1)
    scene.add_lamp(gf.PointLamp((0.0, 0.0, 3.0), power=100.0))
    return scene


def assert_identical(a, b):
    assert a.objects == b.objects and a.sensors == b.sensors
    for name in a.objects:
        assert np.array_equal(a.absorbed(name), b.absorbed(name)), name
        assert np.array_equal(a.stderr(name), b.stderr(name)), name
        if name in a._face_slices:
            assert np.array_equal(a.absorbed(name, per_face=True), b.absorbed(name, per_face=True)), name
            assert np.array_equal(a.stderr(name, per_face=True), b.stderr(name, per_face=True)), name
    for name in a.sensors:
        assert np.array_equal(a.irradiance(name), b.irradiance(name)), name
        assert np.array_equal(a.irradiance_stderr(name), b.irradiance_stderr(name)), name
        assert np.array_equal(a.ppfd(name, per_face=False), b.ppfd(name, per_face=False)), name
    assert a.ledger == b.ledger and a.ledger_stderr == b.ledger_stderr
    for term in a.ledger_spectral:
        assert np.array_equal(a.ledger_spectral[term], b.ledger_spectral[term])
    assert a.segments == b.segments and a.photons == b.photons and a.stop_reason == b.stop_reason == "photons"


@pytest.mark.parametrize("make, spectral", [(grey_scene, "auto"), (spectral_scene, "full"),
                                           (instanced_scene, "full")])
def test_dask_merge_equals_one_process(gl, client, make, spectral):
    scene = make()
    options = dict(photons=24_000, seed=11, wavelengths=(350, 800, 10), batches=6, spectral=spectral)
    alone = gf.trace(scene, **options)
    merged = trace_distributed(scene, client=client, **options)
    assert merged.spectral_strategy == alone.spectral_strategy and (spectral == "auto") == (alone.spectral_strategy != "full")
    assert_identical(alone, merged)
    assert merged.timings["tasks"] == 2 and merged.device == alone.device  # the workers' device, named once
    uneven = trace_distributed(scene, client=client, tasks=4, **options)  # more ranges than workers
    assert_identical(alone, uneven)


def test_components_merge_as_in_one_process(gl, client):
    scene = spectral_scene()
    groups = {"lamps": [lamp.name for lamp in scene.lamps if lamp.name not in ("sun", "sky")],
              "daylight": ["sun", "sky"]}
    options = dict(photons=12_000, seed=2, wavelengths=(400, 800, 25), batches=4, components=groups)
    alone, merged = gf.trace(scene, **options), trace_distributed(scene, client=client, **options)
    assert_identical(alone, merged)
    for name in groups:
        assert_identical(alone.components[name], merged.components[name])


def test_batch_ranges_in_any_order_merge_to_the_same(gl):
    scene = grey_scene()
    settings = gf.TraceSettings.make(photons=10_001, seed=3, wavelengths=(400, 700, 20), batches=7)
    alone = gf.trace(scene, photons=10_001, seed=3, wavelengths=(400, 700, 20), batches=7)
    ranges = [(0, 2), (2, 3), (3, 6), (6, 7)]
    random.Random(5).shuffle(ranges)
    parts = [trace_batches(scene, settings, first, stop) for first, stop in ranges]  # traced out of order
    assert [p.first for p in parts] != sorted(p.first for p in parts)
    assert_identical(alone, merge_batches(scene, settings, list(reversed(parts))))
    # A merger job is the GPU-free accumulator: it has no GL context and no way to trace.
    with gf.TraceJob.merger(scene, settings) as job:
        assert isinstance(job, TraceAccumulator) and not isinstance(job, gf.TraceJob)
        assert not hasattr(job, "trace_batch") and not hasattr(job, "ctx")
    with pytest.raises(InputError, match="missing"):
        merge_batches(scene, settings, parts[:-1] if parts[-1].first != 0 else parts[1:])
    with pytest.raises(InputError, match="given twice"):
        merge_batches(scene, settings, parts + [trace_batches(scene, settings, 2, 3)])
    with pytest.raises(InputError, match="other settings"):
        other = gf.TraceSettings.make(photons=10_001, seed=4, wavelengths=(400, 700, 20), batches=7)
        merge_batches(scene, other, parts)
    with pytest.raises(InputError, match="within the run"):
        trace_batches(scene, settings, 5, 9)


def test_target_accuracy_runs_are_not_split(client):
    scene = grey_scene()
    with pytest.raises(InputError, match="target-accuracy"):
        trace_distributed(scene, client=client, photons=10**6, target_error=0.05)
    with pytest.raises(InputError, match="target-accuracy"):
        trace_batches(scene, gf.TraceSettings.make(photons=10**6, time_limit=5.0), 0, 1)


def test_split_batches_covers_every_batch_once():
    assert split_batches(7, 3) == [(0, 3), (3, 5), (5, 7)]
    assert split_batches(2, 5) == [(0, 1), (1, 2)]
    assert lamp_layout(2.0) == [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
    assert len(lamp_layout(1.0)) == 12


def test_scenes_pickle_with_read_only_data():
    """What Dask ships: photometric presets (read-only keyword mappings), spectra, sun and sky."""
    scene = pickle.loads(pickle.dumps(spectral_scene()))
    lamp = scene.lamps[0]
    assert isinstance(lamp.photometry, gf.Photometry) and lamp.photometry.keywords["TEST"]
    assert not lamp.photometry.candela_table.flags.writeable and not lamp.spectrum.values.flags.writeable
    with pytest.raises(TypeError):
        lamp.photometry.keywords["TEST"] = "changed"
    assert lamp.spectrum(np.array([450.0]))[0] == spectral_scene().lamps[0].spectrum(np.array([450.0]))[0]
    assert [type(x).__name__ for x in scene.lamps[-2:]] == ["SunLamp", "SkyLamp"]


SWEEP = """
[sweep]
name = "two cases"
scene = "greenflux.scenes.sweep_cases:greenhouse_case"

[scene]
lamp = "led_white_toplight"

[axes]
crop = ["tomato", "lettuce"]

[trace]
photons = 16_000
batches = 4
wavelengths = [350, 800, 25]
"""


def test_sweep_writes_one_table(gl, client, tmp_path):
    path = tmp_path / "two.toml"
    path.write_text(SWEEP)
    sweep = read_sweep(path)
    rows, (csv_path, md_path) = run_sweep(sweep, tmp_path / "dask", client=client)
    lines = csv_path.read_text().splitlines()
    header = lines[0].split(",")
    assert len(lines) == 3 and header[:2] == ["case", "crop"]
    assert "ppfd_umol_m2_s[PAR grid 1]" in header and "r_fr[PAR grid 2]" in header and "time_s" in header
    assert [line.split(",")[1] for line in lines[1:]] == ["tomato", "lettuce"]
    assert "| 2 | lettuce |" in md_path.read_text() and " ± " in md_path.read_text()
    assert all(r["photons"] == 16_000 and r["plants_absorbed_w"] > 0 and not r.get("error") for r in rows)
    # The cluster's figures are this process's, bit for bit.
    here, _ = run_sweep(sweep, tmp_path / "here")
    for a, b in zip(rows, here):
        assert {k: v for k, v in a.items() if k != "time_s"} == {k: v for k, v in b.items() if k != "time_s"}


def test_sweep_file_errors_name_the_field(tmp_path):
    doc = {"sweep": {"scene": "greenflux.scenes.sweep_cases:greenhouse_case"}, "axes": {"crop": ["tomato"]}}
    parse_sweep(doc)
    with pytest.raises(InputError, match=r"\[trace\].*photons"):
        parse_sweep({**doc, "trace": {"photons": -5}})
    with pytest.raises(InputError, match="unknown setting 'photon'"):
        parse_sweep({**doc, "trace": {"photon": 5}})
    with pytest.raises(InputError, match=r"\[sweep\] scene: .shutil:rmtree. is not a registered scene builder "
                                         r"\(known: greenhouse_case"):
        parse_sweep({**doc, "sweep": {"scene": "shutil:rmtree"}})
    with pytest.raises(InputError, match="both fixed"):
        parse_sweep({**doc, "scene": {"crop": "rose"}})
    with pytest.raises(InputError, match="non-empty list"):
        parse_sweep({**doc, "axes": {"crop": []}})
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\n")
    with pytest.raises(InputError, match="bad.toml.*not valid TOML"):
        read_sweep(bad)
    from greenflux.apps.cli import main
    bad.write_text(SWEEP.replace("crop = [", "crops = ["))
    assert main(["sweep", str(bad), "--out", str(tmp_path / "out")]) == 2  # the builder takes no 'crops'
