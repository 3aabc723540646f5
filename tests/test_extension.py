"""``make extension``: the zip Blender installs, built here without any download (no network)."""

import ast
import importlib.util
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# Modules Blender itself provides to add-ons (numpy is bundled with Blender).
BLENDER_MODULES = {"bpy", "bpy_extras", "bmesh", "mathutils", "gpu", "gpu_extras", "blf", "bl_ui", "idprop",
                   "addon_utils", "rna_prop_ui", "numpy"}
# Top-level import name -> distribution of a bundled wheel.
IMPORT_NAMES = {"moderngl": "moderngl", "glcontext": "glcontext", "colour": "colour-science", "scipy": "scipy",
                "imageio": "imageio", "PIL": "pillow", "typing_extensions": "typing_extensions",
                "matplotlib": "matplotlib"}


def _builder():
    spec = importlib.util.spec_from_file_location("build_extension", ROOT / "tools" / "build_extension.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


build_extension = _builder()


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    """The zip built with ``--no-wheels``, and the same with a stand-in wheel already downloaded."""
    out = tmp_path_factory.mktemp("ext")
    assert build_extension.main(["--no-wheels", "--out", str(out / "bare")]) == 0
    bare = out / "bare" / "greenflux-0.1.0.zip"
    wheel = out / "six-1.17.0-py2.py3-none-any.whl"
    with zipfile.ZipFile(wheel, "w"):
        pass  # an empty archive stands in for the downloaded wheel
    with_wheel = build_extension.build(ROOT, out / "wheeled", wheels=[wheel])
    return bare, with_wheel


def test_manifest_at_the_zip_root(package):
    bare, _ = package
    with zipfile.ZipFile(bare) as z:
        manifest = tomllib.loads(z.read("blender_manifest.toml").decode("utf-8"))
    assert manifest["id"] == "greenflux" and manifest["type"] == "add-on"
    assert manifest["license"] == ["SPDX:GPL-3.0-or-later"]
    assert manifest["version"] == tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert tuple(map(int, manifest["blender_version_min"].split("."))) >= (4, 2, 0)
    assert manifest["wheels"] == [] and manifest["platforms"] == ["linux-x64"]


def test_zip_holds_the_add_on_and_no_development_files(package):
    bare, _ = package
    with zipfile.ZipFile(bare) as z:
        names = z.namelist()
    assert len(names) == len(set(names))
    for needed in ("__init__.py", "properties.py", "registry.py", "shaders/trace.comp", "core/result.py",
                   "gpu/tracer.py", "operators/__init__.py", "panels/__init__.py", "bridge/export.py"):
        assert needed in names, needed
    assert {n for n in names if n.startswith("shaders/")} >= {
        f"shaders/{p.name}" for p in (ROOT / "shaders").iterdir() if p.suffix in (".glsl", ".comp")}
    for name in names:
        top = name.split("/")[0]
        assert top not in ("tests", "benchmarks", "tools", ".ci", ".venv", "build", "out", ".git", "wheels"), name
        assert "__pycache__" not in name and ".egg-info" not in name and not name.endswith(".pyc"), name
        assert not top.startswith("."), name


def test_zip_lists_and_carries_the_wheels(package):
    _, with_wheel = package
    with zipfile.ZipFile(with_wheel) as z:
        manifest = tomllib.loads(z.read("blender_manifest.toml").decode("utf-8"))
        assert manifest["wheels"] == ["./wheels/six-1.17.0-py2.py3-none-any.whl"]
        assert z.getinfo("wheels/six-1.17.0-py2.py3-none-any.whl").compress_type == zipfile.ZIP_STORED
    # The shipped manifest copy is the zipped one; the one in git keeps an empty list.
    assert (with_wheel.parent / "blender_manifest.toml").read_text() == \
        zipfile.ZipFile(with_wheel).read("blender_manifest.toml").decode()
    assert tomllib.loads((ROOT / "blender_manifest.toml").read_text())["wheels"] == []


def test_blenders_own_validator_accepts_the_zip(package):
    """bpy ships Blender's extension tool (blender_ext.py); its ``validate`` is what Blender and
    extensions.blender.org run on an upload."""
    spec = importlib.util.find_spec("bpy")
    tools = sorted(Path(spec.submodule_search_locations[0]).glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    assert tools, "blender_ext.py not found in the bpy module"
    bare, _ = package
    done = subprocess.run([sys.executable, str(tools[-1]), "validate", str(bare)], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr


def test_wheel_list_is_the_pinned_requirements():
    pins = build_extension.pinned_requirements(ROOT / "requirements.txt")
    wanted = build_extension.wheel_requirements(ROOT / "requirements.txt")
    expected = [pins[build_extension._canonical(p)] for p in (
        "moderngl", "glcontext", "colour-science", "scipy", "imageio", "pillow", "typing_extensions", "matplotlib",
        "contourpy", "cycler", "fonttools", "kiwisolver", "pyparsing", "python-dateutil", "six")]
    assert wanted == expected
    assert all("==" in w for w in wanted)
    names = {build_extension._canonical(w.split("==")[0]) for w in wanted}
    assert not names & {"numpy", "bpy", "pytest", "cython"}  # Blender's own, or development only
    command = build_extension.pip_download_command(wanted, "/tmp/wheels")
    assert command[1:4] == ["-m", "pip", "download"]
    for flag in ("--only-binary=:all:", "--no-deps"):
        assert flag in command
    assert command[command.index("--python-version") + 1] == "3.11"
    platforms = [command[i + 1] for i, c in enumerate(command) if c == "--platform"]
    assert platforms == ["manylinux_2_28_x86_64", "manylinux2014_x86_64"]
    assert command[-len(wanted):] == wanted


def test_every_import_of_the_add_on_is_bundled_or_blenders(package):
    """An import the zip cannot satisfy breaks the installed extension: everything third-party the
    add-on's code imports must come from a bundled wheel or from Blender."""
    bare, _ = package
    bundled = {build_extension._canonical(p) for p in build_extension.WHEEL_PACKAGES}
    with zipfile.ZipFile(bare) as z:
        sources = {n: z.read(n).decode("utf-8") for n in z.namelist() if n.endswith(".py")}
    problems = []
    for name, text in sources.items():
        for node in ast.walk(ast.parse(text, name)):
            if isinstance(node, ast.Import):
                tops = [alias.name.split(".")[0] for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                tops = [node.module.split(".")[0]]
            else:
                continue
            for top in tops:
                if top == "greenflux":
                    problems.append(f"{name}: imports 'greenflux' by name (use relative imports: the extension "
                                    "is bl_ext.<repo>.greenflux)")
                elif top in sys.stdlib_module_names or top in BLENDER_MODULES:
                    continue
                elif build_extension._canonical(IMPORT_NAMES.get(top, top)) not in bundled:
                    problems.append(f"{name}: imports {top!r}, which no bundled wheel provides")
    assert not problems, "\n".join(problems)
