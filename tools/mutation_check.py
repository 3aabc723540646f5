"""Plant known bugs, one at a time, in a temporary copy of the tree, run the tests that should
catch each, and print which were killed (a test failed) and which survived.

    .venv/bin/python tools/mutation_check.py            # every mutation (about 5 minutes here)
    .venv/bin/python tools/mutation_check.py owen ledger  # those whose names contain a word

A surviving mutation is a hole in the suite: the bug would ship. The copy is imported through
PYTHONPATH ahead of the development install (checked for each run), so nothing in the working
tree is touched.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Mutation:
    name: str
    path: str          # file, relative to the repository root
    old: str           # text that must occur exactly once
    new: str
    tests: tuple       # pytest node ids or files expected to catch it


MUTATIONS = (
    Mutation("cosine draw u -> u^1.2", "shaders/lamps.glsl",
             "    float r = sqrt(u1), phi = TWO_PI * u2;\n",
             "    u1 = pow(u1, 1.2);\n    float r = sqrt(u1), phi = TWO_PI * u2;\n",
             ("tests/gpu/test_scattering_directions.py",)),
    Mutation("diffuse directions uniform over the hemisphere", "shaders/lamps.glsl",
             "    float r = sqrt(u1), phi = TWO_PI * u2;\n",
             "    u1 = 1.0 - u1 * u1;\n    float r = sqrt(u1), phi = TWO_PI * u2;\n",
             ("tests/gpu/test_scattering_directions.py",)),
    Mutation("Phong exponent 1/(n+1) -> 1/(n+2)", "shaders/trace.comp",
             "1.0 / (shininess + 1.0)", "1.0 / (shininess + 2.0)",
             ("tests/gpu/test_scattering_directions.py",)),
    Mutation("ledger closure 1e-12 -> 1e-3", "gpu/ledger_closure.py",
             "> 1e-12 * scale + 64.0", "> 1e-3 * scale + 64.0",
             ("tests/gpu/test_ledger_independent.py", "tests/gpu/test_extremes.py")),
    Mutation("Sobol' points digitally shifted, not Owen-scrambled", "shaders/rng.glsl",
             "    x = owen_scramble(x, key.x);\n    y = owen_scramble(y, key.y);\n",
             "    x ^= key.x;\n    y ^= key.y;\n",
             ("tests/gpu/test_error_coverage.py", "tests/gpu/test_inverse_square.py")),
    Mutation("point lamp: cos θ drawn as 1 - 2u² (not uniform)", "shaders/lamps.glsl",
             "float z = 1.0 - 2.0 * first.x, phi = TWO_PI * first.y;",
             "float z = 1.0 - 2.0 * first.x * first.x, phi = TWO_PI * first.y;",
             ("tests/gpu/test_inverse_square.py",)),
    Mutation("batch standard error without Bessel's correction", "core/results/batch_stats.py",
             "return np.sqrt(var_between * b * b / (b - 1))", "return np.sqrt(var_between * b * b / b)",
             ("tests/gpu/test_error_coverage.py", "tests/blender/test_target_accuracy.py")),
    Mutation("escaped photons not counted (grey and sampled strategies)", "shaders/trace.comp",
             "LEDGER_ADD(LEDGER_ESCAPED, channel, power);", "/* escape not counted */",
             ("tests/gpu/test_ledger_independent.py",)),
)


def working_copy(folder: Path) -> Path:
    """The tree as git sees it (tracked and untracked-not-ignored files) under folder/greenflux."""
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"], cwd=ROOT,
                            capture_output=True, check=True).stdout.decode().split("\0")
    dest = folder / "greenflux"
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, dest / name)
    return dest


def run(mutation: Mutation) -> tuple[str, float, str]:
    with tempfile.TemporaryDirectory(prefix="greenflux-mutant-") as tmp:
        copy = working_copy(Path(tmp))
        target = copy / mutation.path
        text = target.read_text(encoding="utf-8")
        old, new = mutation.old, mutation.new
        if text.count(old) != 1:
            return "NOT PLANTED", 0.0, f"{mutation.path}: the text to change occurs {text.count(old)} times"
        target.write_text(text.replace(old, new), encoding="utf-8")
        env = {**os.environ, "PYTHONPATH": tmp}
        where = subprocess.run([sys.executable, "-c", "import greenflux; print(greenflux.__file__)"], cwd=copy,
                               env=env, capture_output=True, text=True)
        if not where.stdout.strip().startswith(str(copy)):
            return "NOT PLANTED", 0.0, f"the copy was not the one imported: {where.stdout.strip() or where.stderr[-200:]}"
        started = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                               *mutation.tests], cwd=copy, env=env, capture_output=True, text=True, timeout=1800)
        seconds = time.perf_counter() - started
        last = (done.stdout.strip().splitlines() or [""])[-1]
        return ("killed" if done.returncode != 0 else "SURVIVED"), seconds, last


def main(argv=None) -> int:
    words = list(argv if argv is not None else sys.argv[1:])
    chosen = [m for m in MUTATIONS if not words or any(w.lower() in m.name.lower() for w in words)]
    print(f"{'mutation':<58} {'verdict':<12} {'s':>6}  tests")
    survived = 0
    for mutation in chosen:
        verdict, seconds, detail = run(mutation)
        survived += verdict != "killed"
        print(f"{mutation.name:<58} {verdict:<12} {seconds:6.0f}  {', '.join(mutation.tests)}: {detail}", flush=True)
    print(f"{len(chosen) - survived} of {len(chosen)} killed")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
