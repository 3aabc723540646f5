"""A Python with nothing but Blender: a venv holding only the PyPI ``bpy`` module and what bpy
itself requires, for testing the built extension as a Blender user gets it.

    python tools/blender_python.py 5.2       # prints the venv's python (made under build/ once)

numpy comes with it in the range the Blender release ships (compatibility.BLENDER_NUMPY: the
PyPI bpy 4.2 asks for any numpy, Blender 4.2 itself ships 1.26), so the extension's wheels are
checked against that numpy and against nothing else of the development venv. Which bpy stands for which Blender series is ``BPY`` below.
"""

from __future__ import annotations

import glob
import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("greenflux_compatibility", ROOT / "compatibility.py")
compatibility = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compatibility)
# Blender series tested -> (its Python, the PyPI bpy module that stands for it): the first and last
# Blender of each Python that compatibility.BLENDER_PYTHONS supports.
BLENDERS = {"4.2": ("3.11", "bpy==4.2.23"), "5.0": ("3.11", "bpy==5.0.1"), "5.1": ("3.13", "bpy==5.1.2"),
            "5.2": ("3.13", "bpy==5.2.3")}


def find_python(version: str) -> str | None:
    """An interpreter of ``version`` (``3.13``): on PATH, or one of pyenv's (this machine's image
    carries pyenv's 3.11 and 3.13)."""
    found = shutil.which(f"python{version}")
    candidates = [found] if found else []
    root = os.environ.get("PYENV_ROOT", os.path.expanduser("~/.pyenv"))
    candidates += sorted(glob.glob(f"{root}/versions/{version}.*/bin/python{version}"), reverse=True)
    for candidate in candidates:
        done = subprocess.run([candidate, "-c", "import sys, venv; print('%d.%d' % sys.version_info[:2])"],
                              capture_output=True, text=True)
        if done.returncode == 0 and done.stdout.strip() == version:
            return candidate
    return None


def blender_python(series: str, folder=None) -> Path:
    """The python of a venv with only the bpy of Blender ``series`` installed (made once, then reused)."""
    version, requirement = BLENDERS[series]
    folder = Path(folder or ROOT / "build" / "blender-python" / requirement.replace("==", "-"))
    python = folder / "bin" / "python"
    stamp = folder / ".installed"
    numpy = compatibility.BLENDER_NUMPY[version]
    if stamp.is_file() and python.is_file() and stamp.read_text(encoding="utf-8") == f"{requirement}\n{numpy}\n":
        return python
    base = find_python(version)
    if base is None:
        raise RuntimeError(f"no Python {version} found (PATH or pyenv): needed to test the extension in "
                           f"the Blender that runs Python {version} ({requirement})")
    shutil.rmtree(folder, ignore_errors=True)
    subprocess.run([base, "-m", "venv", str(folder)], check=True)
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", requirement,
                    numpy], check=True)
    stamp.write_text(f"{requirement}\n{numpy}\n", encoding="utf-8")
    return python


if __name__ == "__main__":
    print(blender_python(sys.argv[1] if len(sys.argv) > 1 else "5.0"))
