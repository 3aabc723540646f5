"""Run tests/gpu/test_inverse_square.py's point lamp over a black plane with its own checks for a
range of seeds, stratified (the default) or not, and print one line per seed and the failures.

    python tools/seed_sweep.py 100 130            # stratified, as in issue 18's sweep
    python tools/seed_sweep.py 100 130 --iid      # stratified=False
"""

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import greenflux as gf  # noqa: E402
from greenflux.core.geometry.triangles import triangle_solid_angle_sr  # noqa: E402
from test_inverse_square import BATCHES, black_plane_scene, check_faces  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("first", type=int)
    parser.add_argument("end", type=int)
    parser.add_argument("--iid", action="store_true", help="stratified=False")
    args = parser.parse_args(argv)
    lamp = gf.PointLamp((0.3, -0.2, 2.0), power=500.0)
    scene, tris = black_plane_scene(lamp)
    truth = 500.0 / (4 * np.pi) * triangle_solid_angle_sr(tris, lamp.position)
    failed = 0
    for seed in range(args.first, args.end):
        res = gf.trace(scene, photons=400_000, seed=seed, batches=BATCHES, stratified=not args.iid)
        got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
        z = (got - truth) / err
        try:
            check_faces(got, err, truth)
            verdict = "pass"
        except AssertionError as exc:
            verdict, failed = f"FAIL ({(str(exc).splitlines() or ['?'])[0]})", failed + 1
        print(f"seed {seed}: chi-square {np.sum(z * z):6.1f} over {len(z)} faces, max |z| {np.abs(z).max():.2f}, "
              f"|z| < 2: {np.mean(np.abs(z) < 2):.3f}  {verdict}", flush=True)
    print(f"{failed} of {args.end - args.first} seeds failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
