"""Mesa 25 as the CPU device on Debian 12: fetched from bookworm-backports into ``.mesa/``.

Run by the Makefile before the tests, the demo and the benchmarks. It asks the system's EGL which
Mesa it has (a subprocess, so this process loads no GL); where that is Mesa older than 25 on
Debian 12, it lists bookworm-backports in the apt sources the way Debian documents it (a deb822
file in /etc/apt/sources.list.d/, https://backports.debian.org/Instructions/), downloads the six
packages below (about 10 MB, the versions pinned here, else the suite's current one, said so),
unpacks them with ``dpkg -x`` into ``.mesa/`` (nothing is installed system-wide), writes an EGL
vendor file naming its libEGL_mesa by absolute path, and checks that a context made through it
(gpu/mesa_runtime.py) reports Mesa 25 or later before marking the folder ready. Anything missing
(no root, no network, another system) leaves the system's Mesa in use, with one line saying why:
the suite passes on either.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FOLDER = ROOT / ".mesa"
READY = FOLDER / "ready"
SOURCES = Path("/etc/apt/sources.list.d/debian-backports.sources")
SOURCE_TEXT = """Types: deb
URIs: http://deb.debian.org/debian
Suites: bookworm-backports
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
"""
PACKAGES = {"mesa-libgallium": "25.0.7-2~bpo12+1", "libegl-mesa0": "25.0.7-2~bpo12+1",
            "libgbm1": "25.0.7-2~bpo12+1", "libdrm2": "2.4.123-1~bpo12+1",
            "libdrm-amdgpu1": "2.4.123-1~bpo12+1", "libdrm-intel1": "2.4.123-1~bpo12+1"}
PROBE = "from greenflux.gpu.context import create_context; print(create_context('egl').info['GL_VERSION'])"


def egl_version(mesa_dir: Path | None) -> str:
    """GL_VERSION of an EGL context made in a fresh process (with ``mesa_dir`` as the project's Mesa)."""
    env = {k: v for k, v in os.environ.items() if k not in ("GREENFLUX_MESA_DIR", "__EGL_VENDOR_LIBRARY_FILENAMES")}
    if mesa_dir is not None:
        env["GREENFLUX_MESA_DIR"] = str(mesa_dir)
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env,
                          timeout=120)
    if done.returncode != 0:
        raise RuntimeError((done.stderr.strip().splitlines() or ["no EGL context"])[-1])
    return done.stdout.strip()


def _debian_12() -> bool:
    try:
        return Path("/etc/debian_version").read_text().startswith("12")
    except OSError:
        return False


def _run(*command):
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command[:3])}: {(done.stderr.strip().splitlines() or ['failed'])[-1]}")
    return done.stdout


def fetch() -> str:
    """Download and unpack the packages into FOLDER; returns the versions used."""
    if not SOURCES.exists():
        SOURCES.write_text(SOURCE_TEXT)
    _run("apt-get", "update", "-qq")
    with tempfile.TemporaryDirectory() as debs:
        used = []
        for name, version in PACKAGES.items():
            try:
                subprocess.run(["apt-get", "download", "-qq", f"{name}={version}"], cwd=debs, check=True,
                               capture_output=True)
                used.append(f"{name} {version}")
            except subprocess.CalledProcessError:  # backports has moved on: its current version
                _run("sh", "-c", f"cd {debs} && apt-get download -qq -t bookworm-backports {name}")
                used.append(f"{name} (bookworm-backports' current; {version} is gone)")
        shutil.rmtree(FOLDER, ignore_errors=True)
        FOLDER.mkdir()
        for deb in sorted(Path(debs).glob("*.deb")):
            _run("dpkg", "-x", str(deb), str(FOLDER))
    vendor = json.loads((FOLDER / "usr/share/glvnd/egl_vendor.d/50_mesa.json").read_text())
    vendor["ICD"]["library_path"] = str(FOLDER / "usr/lib/x86_64-linux-gnu/libEGL_mesa.so.0")
    (FOLDER / "50_mesa.json").write_text(json.dumps(vendor, indent=1) + "\n")
    return ", ".join(used)


def main() -> int:
    if READY.exists():
        print(f"mesa: {READY.read_text().splitlines()[0]} from {FOLDER}")
        return 0
    try:
        system = egl_version(None)
    except Exception as exc:
        print(f"mesa: no EGL context to check the system's Mesa ({exc}); nothing fetched")
        return 0
    version = system.split("Mesa ")[-1] if "Mesa " in system else None
    if version is None or int(version.split(".")[0]) >= 25:
        print(f"mesa: the system's OpenGL ({system}) is used")
        return 0
    if not (_debian_12() and os.geteuid() == 0 and shutil.which("apt-get")):
        print(f"mesa: the system's Mesa {version} is used (Mesa 25 is fetched on Debian 12 as root only)")
        return 0
    try:
        used = fetch()
        ours = egl_version(FOLDER)
    except Exception as exc:
        shutil.rmtree(FOLDER, ignore_errors=True)
        print(f"mesa: the system's Mesa {version} is used: fetching Mesa 25 failed ({exc})")
        return 0
    READY.write_text(ours + "\n" + used + "\n")
    print(f"mesa: {ours} from bookworm-backports in {FOLDER} ({used}); the system's is {version}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
