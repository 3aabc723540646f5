"""Sweep files name registered scene builders, never a module to import (issue 12, item 2).

The attack of the issue (``scene = "shutil:rmtree"`` with ``[scene] path``) is refused with the
folder intact; unknown names are refused with the known ones listed; builders registered from
Python and through a ``greenflux.scenes`` entry point of an installed (here: fake) distribution
run end to end; a parsed sweep carries its builder to a fresh process (a Dask worker's view)."""

import pickle
import subprocess
import sys
import textwrap

import pytest

import greenflux as gf
from greenflux.apps.cli import main as cli_main
from greenflux.core.errors import InputError
from greenflux.core.sweep.scene_registry import (ENTRY_POINT_GROUP, register_scene, scene_builder, scene_name,
                                           scene_names, unregister_scene)
from greenflux.core.geometry.sensor import sensor_grid
from greenflux.core.sweep.sweep_file import Sweep, parse_sweep, read_sweep
from greenflux.scenes.primitives import grid_plane
from greenflux.scenes.sweep_cases import greenhouse_case
from greenflux.apps.sweep import run_sweep

ATTACK = """
[sweep]
scene = "shutil:rmtree"

[scene]
path = {path!r}

[axes]
ignore_errors = [true]
"""


def test_the_issue_attack_is_refused_and_the_folder_survives(tmp_path, capsys):
    victim = tmp_path / "victim"
    (victim / "inside").mkdir(parents=True)
    (victim / "inside" / "keep.txt").write_text("still here")
    sweep_file = tmp_path / "attack.toml"
    sweep_file.write_text(ATTACK.format(path=str(victim)))
    try:
        code = cli_main(["sweep", str(sweep_file), "--out", str(tmp_path / "out")])
    except Exception as exc:  # the code before issue 12 crashed after the call: the folder was gone
        code = f"raised {type(exc).__name__}: {exc}"
    assert victim.is_dir() and (victim / "inside" / "keep.txt").read_text() == "still here", \
        f"the sweep file deleted the folder (the command gave {code!r})"
    assert code == 2
    err = capsys.readouterr().err
    assert "attack.toml" in err and "[sweep] scene" in err and "'shutil:rmtree'" in err and "greenhouse_case" in err
    with pytest.raises(InputError, match=r"attack\.toml.*\[sweep\] scene.*not a registered.*known: greenhouse_case"):
        read_sweep(sweep_file)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("scene", ["os:system", "builtins:eval", "greenflux.scenes.sweep_cases:lamp_layout",
                                   "greenflux.scenes.sweep_cases", "shutil", "", 7, ["greenhouse_case"]])
def test_unregistered_scenes_are_refused_with_the_known_names(scene):
    doc = {"sweep": {"scene": scene}, "axes": {"crop": ["tomato"]}}
    with pytest.raises(InputError, match=r"'s\.toml': \[sweep\] scene: .*\(known: greenhouse_case[,;]"):
        parse_sweep(doc, source="s.toml")
    with pytest.raises(InputError, match=r"\[sweep\] scene: missing \(known: greenhouse_case"):
        parse_sweep({"axes": {"crop": ["tomato"]}}, source="s.toml")


def test_the_old_module_function_spelling_reads_as_the_registered_builder():
    sweep = parse_sweep({"sweep": {"scene": "greenflux.scenes.sweep_cases:greenhouse_case"},
                         "axes": {"crop": ["tomato"]}})
    assert sweep.builder == "greenhouse_case" and sweep.load_builder() is greenhouse_case
    assert read_sweep("examples/sweep_greenhouse.toml").build is greenhouse_case
    assert "greenhouse_case" in scene_names() and scene_builder("greenhouse_case") is greenhouse_case


def test_scene_and_axes_keys_must_be_builder_keywords():
    doc = {"sweep": {"scene": "greenhouse_case"}, "axes": {"crop": ["tomato"]}}
    with pytest.raises(InputError, match=r"\[scene\] path: the scene builder 'greenhouse_case' takes no keyword "
                                         r"'path' \(it takes: lamp, spacing_m, crop"):
        parse_sweep({**doc, "scene": {"path": "/"}})
    with pytest.raises(InputError, match=r"\[axes\] crops: .* takes no keyword 'crops'"):
        parse_sweep({**doc, "axes": {"crops": ["tomato"]}})
    register_scene("needs_size", lambda size_m, *, power_w=1.0: None)
    try:
        with pytest.raises(InputError, match="'needs_size' needs 'size_m': set it in"):
            parse_sweep({"sweep": {"scene": "needs_size"}, "axes": {"power_w": [1.0]}})
    finally:
        unregister_scene("needs_size")


def tiny_room(size_m=2.0, power_w=10.0) -> gf.Scene:
    """A floor (matched by the default plants pattern), a point lamp above it and a sensor grid."""
    scene = gf.Scene()
    v, f = grid_plane(size_m, size_m, 2, 2)
    scene.add_mesh("Plant floor", v, f, gf.Material("floor", reflectance=0.3))
    scene.add_sensor("grid", *sensor_grid(size_m, size_m, 2, 2, height_m=0.5))
    scene.add_lamp(gf.PointLamp((0.0, 0.0, 1.0), power=power_w))
    return scene


@pytest.fixture
def tiny_registered():
    register_scene("tiny_room", tiny_room)
    yield "tiny_room"
    unregister_scene("tiny_room")


def test_register_scene_refuses_bad_names_other_builders_and_non_callables(tiny_registered):
    register_scene("tiny_room", tiny_room)  # the same builder again: nothing changes
    for name in ("a:b", "", "two words", "1st", "x" * 101, None, 3):
        with pytest.raises(InputError, match="scene name"):
            register_scene(name, tiny_room)
    with pytest.raises(InputError, match="'tiny_room' is already registered for .*tiny_room"):
        register_scene("tiny_room", greenhouse_case)
    with pytest.raises(InputError, match="'greenhouse_case' is already registered"):
        register_scene("greenhouse_case", tiny_room)
    with pytest.raises(InputError, match="must be callable"):
        register_scene("not_callable", "shutil:rmtree")
    register_scene("greenhouse_case", greenhouse_case)  # the project's own, as it is: allowed
    assert scene_names() == tuple(sorted(scene_names())) and {"greenhouse_case", "tiny_room"} <= set(scene_names())
    with pytest.raises(InputError, match=r"known: greenhouse_case, tiny_room"):
        scene_name("tiny_rooms")
    assert scene_name(f"{tiny_room.__module__}:{tiny_room.__qualname__}") == "tiny_room"


TINY = """
[sweep]
scene = "tiny_room"

[scene]
power_w = 20.0

[axes]
size_m = [1.0, 2.0]

[trace]
photons = 8_000
batches = 2
wavelengths = [400, 700, 100]
"""


def test_a_registered_builder_runs_end_to_end(gl, tiny_registered, tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    sweep = read_sweep(path)
    assert sweep.builder == "tiny_room" and sweep.build is tiny_room
    rows, (csv_path, md_path) = run_sweep(sweep, tmp_path / "out")
    assert [r["size_m"] for r in rows] == [1.0, 2.0] and not any(r.get("error") for r in rows)
    assert all(r["photons"] == 8_000 and r["plants_absorbed_w"] > 0 for r in rows)
    assert "ppfd_umol_m2_s[grid]" in csv_path.read_text() and "Scene builder `tiny_room`" in md_path.read_text()
    unregister_scene("tiny_room")  # a parsed sweep keeps its builder; a new read refuses the name
    assert sweep.load_builder() is tiny_room
    with pytest.raises(InputError, match=r"tiny\.toml.*\[sweep\] scene: 'tiny_room' is not a registered"):
        read_sweep(path)
    with pytest.raises(InputError, match="not a registered"):
        Sweep("tiny_room", {"size_m": [1.0]}, source=str(path)).load_builder()


FAKE_MODULE = '''
import greenflux as gf

LOADED = []


def bench_trial(benches=1):
    LOADED.append(benches)
    return gf.Scene()
'''
FAKE_ENTRY_POINTS = f"""
[{ENTRY_POINT_GROUP}]
bench_trial = gf_fake_scenes:bench_trial
broken = gf_fake_missing_module:builder
greenhouse_case = gf_fake_scenes:bench_trial

[console_scripts]
not_a_scene = gf_fake_scenes:bench_trial
"""


@pytest.fixture
def fake_distribution(tmp_path, monkeypatch):
    """A real installed distribution as importlib.metadata sees one: a module and its dist-info."""
    (tmp_path / "gf_fake_scenes.py").write_text(FAKE_MODULE)
    info = tmp_path / "gf_fake_scenes-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: gf-fake-scenes\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(FAKE_ENTRY_POINTS)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "gf_fake_scenes", raising=False)
    yield tmp_path
    sys.modules.pop("gf_fake_scenes", None)


def test_an_entry_point_of_an_installed_package_resolves_when_named(fake_distribution):
    names = scene_names()
    assert {"bench_trial", "broken", "greenhouse_case"} <= set(names) and "not_a_scene" not in names
    assert "gf_fake_scenes" not in sys.modules  # listed from the metadata, not imported
    assert scene_builder("greenhouse_case") is greenhouse_case  # the project's own name is not taken over
    assert "gf_fake_scenes" not in sys.modules
    sweep = parse_sweep({"sweep": {"scene": "bench_trial"}, "axes": {"benches": [1, 2]}})
    module = sys.modules["gf_fake_scenes"]
    assert sweep.build is module.bench_trial and isinstance(sweep.load_builder()(benches=2), gf.Scene)
    assert parse_sweep({"sweep": {"scene": "gf_fake_scenes:bench_trial"}, "axes": {"benches": [1]}}).builder \
        == "bench_trial"  # the entry point's value is its qualified name
    with pytest.raises(InputError, match=r"\[axes\] rows: the scene builder 'bench_trial' takes no keyword"):
        parse_sweep({"sweep": {"scene": "bench_trial"}, "axes": {"rows": [1]}})
    with pytest.raises(InputError, match=r"scene 'broken': the entry point 'gf_fake_missing_module:builder' of "
                                         r"the package 'gf-fake-scenes' does not load \(ModuleNotFoundError"):
        parse_sweep({"sweep": {"scene": "broken"}, "axes": {"x": [1]}})
    with pytest.raises(InputError, match="not a registered"):
        parse_sweep({"sweep": {"scene": "not_a_scene"}, "axes": {"benches": [1]}})


def run_python(code: str, *args) -> str:
    done = subprocess.run([sys.executable, "-c", textwrap.dedent(code), *args], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_parsed_sweep_carries_its_builder_to_another_process(tmp_path):
    """What a Dask worker gets: Dask pickles the sweep (distributed.protocol.pickle: a builder in a
    script's __main__ by value, others by reference to their importable module)."""
    pickle_file = tmp_path / "sweep.pickle"
    run_python("""
        import sys
        import greenflux as gf
        from distributed.protocol.pickle import dumps
        from greenflux.core.sweep.scene_registry import register_scene
        from greenflux.core.sweep.sweep_file import parse_sweep

        def script_room(power_w=1.0):      # lives in this script only
            scene = gf.Scene()
            scene.add_lamp(gf.PointLamp((0.0, 0.0, 1.0), power=power_w))
            return scene

        register_scene("script_room", script_room)
        sweeps = [parse_sweep({"sweep": {"scene": "script_room"}, "axes": {"power_w": [2.0]}}),
                  parse_sweep({"sweep": {"scene": "greenhouse_case"}, "axes": {"crop": ["tomato"]}})]
        open(sys.argv[1], "wb").write(dumps(sweeps))
    """, str(pickle_file))
    out = run_python("""
        import pickle, sys
        from greenflux.core.sweep.scene_registry import scene_names
        script, own = pickle.loads(open(sys.argv[1], "rb").read())
        scene = script.load_builder()(**script.builder_kwargs(script.cases()[0]))
        print(script.builder, "script_room" in scene_names(), scene.lamps[0].power, own.load_builder().__module__)
    """, str(pickle_file))
    assert out.split() == ["script_room", "False", "2.0", "greenflux.scenes.sweep_cases"]
    sweep = parse_sweep({"sweep": {"scene": "greenhouse_case"}, "axes": {"crop": ["tomato"]}})
    assert pickle.loads(pickle.dumps(sweep)) == sweep
