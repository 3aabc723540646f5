"""How long enabling the extension takes: ``import greenflux; greenflux.register()`` in fresh processes.

    .venv/bin/python tools/register_time.py            # median of 7 fresh processes
    .venv/bin/python tools/register_time.py --runs 15

Each run is a new interpreter that imports bpy first (Blender has it loaded before it enables an
add-on, so its cost is excluded), then times the import and register() and lists which of the
heavy run-time modules they pulled in: all of them should wait for their first use (a trace, a
chart, a preview, a preset's spectrum), so the list should be empty.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

from greenflux.compatibility import RUNTIME_MODULES

# The bundled wheels' modules and the ones they bring (Pillow with matplotlib, imageio with
# colour-science), as tests/blender/test_blender_register.py checks them.
HEAVY_MODULES = RUNTIME_MODULES + ("PIL", "imageio")

# Run in each fresh process; prints one JSON line.
_CHILD = f"""
import json, sys, time
import bpy
start = time.perf_counter()
import greenflux
greenflux.register()
seconds = time.perf_counter() - start
print(json.dumps({{"seconds": seconds, "heavy": [m for m in {HEAVY_MODULES!r} if m in sys.modules]}}))
"""


def one_run(python: str = sys.executable) -> dict:
    """One fresh process: {"seconds": import + register() time, "heavy": heavy modules imported}."""
    done = subprocess.run([python, "-c", _CHILD], capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="fresh processes to time (default 7)")
    args = parser.parse_args(argv)
    runs = [one_run() for _ in range(args.runs)]
    seconds = sorted(r["seconds"] for r in runs)
    heavy = sorted({m for r in runs for m in r["heavy"]})
    print(f"import greenflux + register(): median {statistics.median(seconds) * 1000:.0f} ms "
          f"(min {seconds[0] * 1000:.0f}, max {seconds[-1] * 1000:.0f} ms, {args.runs} fresh processes, bpy excluded)")
    print(f"heavy modules imported: {', '.join(heavy) if heavy else 'none'}")


if __name__ == "__main__":
    main()
