"""``make extension``: the zips Blender installs, built here without any download (no network);
tests/blender/test_extension_install.py builds the real ones, installs and uses them."""

import importlib.util
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _builder():
    spec = importlib.util.spec_from_file_location("build_extension", ROOT / "tools" / "build_extension.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


build_extension = _builder()


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    """The zips built with ``--no-wheels`` ({platform: zip}), and the linux one with a stand-in
    wheel."""
    out = tmp_path_factory.mktemp("ext")
    assert build_extension.main(["--no-wheels", "--out", str(out / "bare")]) == 0
    bare = {p: out / "bare" / f"greenflux-0.1.0-{p.replace('-', '_')}.zip" for p in ("linux-x64", "windows-x64")}
    wheel = out / "six-1.17.0-py2.py3-none-any.whl"
    with zipfile.ZipFile(wheel, "w"):
        pass  # an empty archive stands in for a downloaded wheel
    with_wheel, = build_extension.build(ROOT, out / "wheeled", wheels={"linux-x64": [wheel]}, platforms=["linux-x64"])
    return bare, with_wheel


def _manifest(path):
    with zipfile.ZipFile(path) as z:
        return tomllib.loads(z.read("blender_manifest.toml").decode("utf-8"))


def test_one_zip_per_platform_with_its_manifest_at_the_root(package):
    bare, _ = package
    for platform, path in bare.items():
        manifest = _manifest(path)
        assert manifest["id"] == "greenflux" and manifest["type"] == "add-on"
        assert manifest["license"] == ["SPDX:GPL-3.0-or-later"]
        assert manifest["version"] == tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
        assert manifest["wheels"] == [] and manifest["platforms"] == [platform]


def test_manifest_states_what_compatibility_declares():
    """The Blender range and platforms of the manifest in git are compatibility.py's."""
    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    compatibility = build_extension.compatibility
    assert manifest["platforms"] == list(compatibility.PLATFORMS)
    assert not any(p.startswith("macos") for p in manifest["platforms"])  # no compute shaders there
    assert (manifest["blender_version_min"], manifest["blender_version_max"]) == \
        compatibility.manifest_version_range() == ("4.2.0", "5.3.0")
    assert manifest["wheels"] == []  # written into each zip's copy only


def test_zip_holds_the_add_on_and_no_development_files(package):
    bare, _ = package
    with zipfile.ZipFile(bare["linux-x64"]) as z:
        names = z.namelist()
    assert len(names) == len(set(names))
    for needed in ("__init__.py", "compatibility.py", "properties.py", "registry.py", "shaders/trace.comp",
                   "core/results/result.py", "gpu/tracer.py", "operators/__init__.py", "panels/__init__.py",
                   "bridge/export.py"):
        assert needed in names, needed
    assert {n for n in names if n.startswith("shaders/")} >= {
        f"shaders/{p.name}" for p in (ROOT / "shaders").iterdir() if p.suffix in (".glsl", ".comp")}
    for name in names:
        top = name.split("/")[0]
        assert top not in ("tests", "benchmarks", "tools", ".ci", ".venv", "build", "out", ".git", "wheels"), name
        assert "__pycache__" not in name and ".egg-info" not in name and not name.endswith(".pyc"), name
        assert not top.startswith(".") and not top.startswith("requirements"), name


def test_zip_lists_and_carries_the_wheels(package):
    _, with_wheel = package
    with zipfile.ZipFile(with_wheel) as z:
        manifest = tomllib.loads(z.read("blender_manifest.toml").decode("utf-8"))
        assert manifest["wheels"] == ["./wheels/six-1.17.0-py2.py3-none-any.whl"]
        assert z.getinfo("wheels/six-1.17.0-py2.py3-none-any.whl").compress_type == zipfile.ZIP_STORED
    assert tomllib.loads((ROOT / "blender_manifest.toml").read_text())["wheels"] == []


def test_no_half_written_zip_is_left_behind(package, tmp_path):
    bare, _ = package
    assert not [p for p in Path(bare["linux-x64"]).parent.iterdir() if p.name.startswith(".")]
    with pytest.raises(FileNotFoundError):
        build_extension.build(ROOT, tmp_path, wheels={"linux-x64": [tmp_path / "absent-1.0-py3-none-any.whl"]},
                              platforms=["linux-x64"])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("platform", ["linux-x64", "windows-x64"])
def test_blenders_own_validator_accepts_the_zip(package, platform):
    """bpy ships Blender's extension tool (blender_ext.py); its ``validate`` is what Blender and
    extensions.blender.org run on an upload."""
    spec = importlib.util.find_spec("bpy")
    tools = sorted(Path(spec.submodule_search_locations[0]).glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    assert tools, "blender_ext.py not found in the bpy module"
    bare, _ = package
    done = subprocess.run([sys.executable, str(tools[-1]), "validate", str(bare[platform])], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_resolver_is_asked_per_platform_and_python_with_blenders_numpy(tmp_path):
    """The wheels are pip's resolution (never a hand-kept list): binary only, for the platform's
    tags and the Python, constrained by requirements.txt's pins and by the numpy Blender ships."""
    compatibility = build_extension.compatibility
    pins = build_extension.pinned_requirements(ROOT / "requirements.txt")
    for python, numpy in (("3.11", "numpy>=1.26,<2"), ("3.13", "numpy>=2.2,<3")):
        constraints = build_extension.constraints(python)
        assert constraints[-1] == numpy == compatibility.BLENDER_NUMPY[python]
        assert not [c for c in constraints[:-1] if c.lower().startswith(("numpy", "bpy"))]
        assert set(constraints[:-1]) == {v for k, v in pins.items() if k not in ("numpy", "bpy")}
        for platform, tags in compatibility.PLATFORMS.items():
            command = build_extension.resolve_command(python, platform, "req.txt", "con.txt", "report.json")
            assert command[1:6] == ["-m", "pip", "install", "--dry-run", "--ignore-installed"]
            assert "--only-binary=:all:" in command and "--no-deps" not in command
            assert command[command.index("--python-version") + 1] == python
            assert command[command.index("--report") + 1] == "report.json"
            assert [command[i + 1] for i, c in enumerate(command) if c == "--platform"] == list(tags)
            assert command[-4:] == ["-r", "req.txt", "-c", "con.txt"]
    assert compatibility.PLATFORMS["windows-x64"] == ("win_amd64",)


def test_extension_requirements_are_the_tested_pins():
    """requirements-extension.txt names what the add-on imports, at the development venv's versions."""
    pins = build_extension.pinned_requirements(ROOT / "requirements.txt")
    wanted = build_extension.pinned_requirements(ROOT / "requirements-extension.txt")
    assert set(wanted) == {"moderngl", "colour-science", "scipy", "matplotlib"}
    assert all(pins[name] == pin for name, pin in wanted.items())
    assert "numpy" not in wanted  # Blender's


def test_pure_wheels_must_agree_across_pythons():
    one = {"name": "cycler", "version": "0.12.1", "wheel": "cycler-0.12.1-py3-none-any.whl"}
    other = {"name": "cycler", "version": "0.13.0", "wheel": "cycler-0.13.0-py3-none-any.whl"}
    build_extension.check_pure_wheels_agree({"3.11": [one], "3.13": [one]}, "linux-x64")
    with pytest.raises(SystemExit, match="cycler"):
        build_extension.check_pure_wheels_agree({"3.11": [one], "3.13": [other]}, "linux-x64")


def test_manifest_for_platform_keeps_the_rest():
    text = (ROOT / "blender_manifest.toml").read_text()
    packed = tomllib.loads(build_extension.manifest_for_platform(text, "windows-x64", ["a/x-1-py3-none-any.whl"]))
    original = tomllib.loads(text)
    assert packed["platforms"] == ["windows-x64"] and packed["wheels"] == ["./wheels/x-1-py3-none-any.whl"]
    assert {k: v for k, v in packed.items() if k not in ("platforms", "wheels")} == \
        {k: v for k, v in original.items() if k not in ("platforms", "wheels")}
