"""The project's Mesa 25 as the CPU device (gpu/mesa_runtime.py, tools/mesa_backports.py), and the
older Mesa a user may still have: its loop limit known by version, and photon paths of any length
there too, by suspending and resuming photons (gpu/photon_resume.py)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from greenflux.core.errors import GLContextError
from greenflux.gpu.context import describe
from greenflux.gpu.mesa_runtime import MESA_DIR_ENV, has_loop_limit, load_mesa, loaded_mesa, mesa_version

ROOT = Path(__file__).resolve().parents[2]
PROJECT_MESA = ROOT / ".mesa"
WHITE_BOX = """
import sys, warnings
sys.path[:0] = [{tests!r}, {gpu_tests!r}]
warnings.simplefilter("ignore")
import greenflux as gf
from test_extremes import _white_box
try:
    res = gf.trace(_white_box(), photons=640, seed=12, max_depth=10_000, batches=4)
    print("closed", res.features.get("RESUME_SEGMENTS", 0), res.ledger_residual(), res.ledger["absorbed"], res.device)
except RuntimeError as e:
    print("refused", str(e))
"""


def _fetch_expected() -> bool:
    """Where tools/mesa_backports.py fetches Mesa 25: Debian 12, as root (CI here)."""
    try:
        return Path("/etc/debian_version").read_text().startswith("12") and os.geteuid() == 0
    except OSError:
        return False


def _white_box_in(env) -> str:
    code = WHITE_BOX.format(tests=str(ROOT / "tests"), gpu_tests=str(ROOT / "tests" / "gpu"))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.strip()


def test_versions_and_the_loop_limit():
    assert mesa_version("llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 22.3.6 | Mesa") == (22, 3)
    assert mesa_version("4.5 (Core Profile) Mesa 25.0.7-2~bpo12+1") == (25, 0)
    assert mesa_version("NVIDIA H100 | 4.6.0 NVIDIA 550.54 | NVIDIA Corporation") is None
    assert has_loop_limit("llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 22.3.6 | Mesa")
    assert not has_loop_limit("llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 25.0.7-2~bpo12+1 | Mesa")
    assert not has_loop_limit("NVIDIA H100 | 4.6.0 NVIDIA 550.54 | NVIDIA Corporation")


def test_make_test_traces_on_mesa_25_where_it_is_fetched(gl):
    """On Debian 12 as root (CI) `make test` runs on the fetched Mesa 25, and res.device says so.
    (What this process loaded decides, not the environment: an in-process CLI run sets it.)"""
    if loaded_mesa() is None:
        if os.environ.get("CI") and _fetch_expected():
            pytest.fail(f"CI on Debian 12 must trace on the project's Mesa 25, but {MESA_DIR_ENV} is unset "
                        f"(see `make mesa`: {(PROJECT_MESA / 'ready').exists() and 'fetched' or 'not fetched'})")
        pytest.skip(f"{MESA_DIR_ENV} unset: the system's GL is the device here ({describe(gl)})")
    assert mesa_version(describe(gl)) >= (25, 0), describe(gl)


def test_a_mesa_folder_without_its_files_is_named(tmp_path):
    with pytest.raises(GLContextError, match=f"{MESA_DIR_ENV}=.*{tmp_path.name}.*50_mesa.json"):
        load_mesa(tmp_path)


@pytest.mark.parametrize("which", ["project", "system"])
def test_the_white_box_closes_on_every_mesa_here(which):
    """The R = 0.999 box at max_depth 10000, in a fresh process on each Mesa this machine has. On
    Mesa 25 no photon is suspended; on Mesa 22.3 (Debian 12's own), whose loop limit once cut
    these paths and made the ledger check refuse the trace, photons are suspended and resumed.
    Both close the ledger and absorb 10 (1 - 0.999^10000) W: every photon leaves 1 - R of what it
    carries at each of its 10000 walls, so there is no noise to allow for."""
    env = {k: v for k, v in os.environ.items() if k not in (MESA_DIR_ENV, "__EGL_VENDOR_LIBRARY_FILENAMES")}
    env.pop("GREENFLUX_RESUME_SEGMENTS", None)
    if which == "project":
        if not (PROJECT_MESA / "ready").exists():
            pytest.skip("no project Mesa here (tools/mesa_backports.py fetches it on Debian 12 as root)")
        env[MESA_DIR_ENV] = str(PROJECT_MESA)
    out = _white_box_in(env)
    word, segments, residual, absorbed, device = out.split(maxsplit=4)
    assert word == "closed" and float(residual) < 1e-12, out
    assert float(absorbed) == pytest.approx(10.0 * (1.0 - 0.999 ** 10_000), rel=1e-9)
    assert (int(segments) > 0) == has_loop_limit(device), out
    if which == "project":
        assert mesa_version(device) >= (25, 0), device
