"""Command line: ``python -m greenflux demo | bench | spectral-study``."""

from __future__ import annotations

import argparse
import sys


def demo(args) -> int:
    """Trace the paper's complex scene once and print its ledger and throughput."""
    from . import trace
    from .benchmarks.report import machine_line
    from .scenes.paper import complex_scene

    scene = complex_scene()
    res = trace(scene, photons=args.photons, max_depth=10, seed=1, wavelengths=(300, 800, 5))
    t = res.timings
    print(f"GreenFlux demo: the GPUFlux paper's complex scene ({len(scene.meshes)} objects, "
          f"{scene.triangle_count} triangles), {args.photons:.3g} photons, 100 buckets")
    print(machine_line(res))
    print(f"spectral strategy: {res.spectral_strategy}; traced in {t['trace_s']:.2f} s: "
          f"{args.photons / t['trace_s']:.3g} photons/s, {res.segments / t['trace_s']:.3g} ray segments/s; "
          f"BVH built in {t['bvh_build_s']:.3f} s")
    print(res.summary())
    top = sorted(res.objects, key=res.total, reverse=True)[:5]
    print("most absorbing objects (W ± 1σ):")
    for name in top:
        print(f"  {name:<10} {res.total(name):10.4f} ± {res.total_stderr(name):.4f}")
    return 0


def bench(args) -> int:
    from .benchmarks.paper_bench import run
    print(run(tuple(args.photons), tuple(args.spectral)))
    return 0


def spectral_study(args) -> int:
    from .benchmarks.spectral_strategy import run
    print(run(args.photons))
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m greenflux", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", help="trace the bundled demo scene and print the energy ledger")
    p.add_argument("--photons", type=int, default=10**6)
    p.set_defaults(func=demo)
    p = sub.add_parser("bench", help="the paper's complex-scene benchmark (prints a table)")
    p.add_argument("--photons", type=int, nargs="+", default=[10**6, 10**7])
    p.add_argument("--spectral", nargs="+", default=["auto", "full"], choices=["auto", "full", "sampled"])
    p.set_defaults(func=bench)
    p = sub.add_parser("spectral-study", help="error per second of the spectral strategies")
    p.add_argument("--photons", type=int, default=4 * 10**5)
    p.set_defaults(func=spectral_study)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
