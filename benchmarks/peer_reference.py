"""A recorded run of the peers (Mitsuba 3, Embree) on the paper's complex scene, so that the
comparison with GreenFlux runs where the peers are not installed (CI): tests/data/peer_reference.json.

    python -m greenflux.benchmarks.peer_reference      # record it again (needs requirements-bench.txt)

The file keeps each engine's version and settings with its absorbed watts and 1σ errors per
object (batch means over 16 batches, seed and photons as recorded); tests/gpu/test_peer_reference.py
traces the same scene with GreenFlux and compares, and tests/core/test_peers.py records a fresh copy
wherever the peers are installed and checks that it agrees with the stored one.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from . import peers
from .peer_tracers import BATCHES, MAX_DEPTH

REFERENCE = Path(__file__).resolve().parent.parent / "tests" / "data" / "peer_reference.json"
PEERS = ("mitsuba", "embree")
PHOTONS = 1_000_000
SEED = 5


def record(path=REFERENCE, photons: int = PHOTONS, seed: int = SEED) -> dict:
    """Trace the scene with each peer (each in its own process) and write the reference."""
    runs = peers.measure(PEERS, photons=photons, seed=seed)
    failed = [f"{r.engine}: {r.error}" for r in runs if not r.ran]
    if failed:
        raise RuntimeError("cannot record the peer reference: " + "; ".join(failed))
    document = {"scene": "greenflux.scenes.paper.complex_scene()", "photons": photons, "seed": seed,
                "max_depth": MAX_DEPTH, "batches": BATCHES, "wavelengths": list(peers.WAVELENGTHS),
                "runs": [{k: v for k, v in r.__dict__.items() if k not in ("seconds", "load_before", "info")}
                         for r in runs]}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    return document


def load(path=REFERENCE) -> tuple[dict, list[peers.EngineRun]]:
    """The stored reference: (its settings, one EngineRun per peer)."""
    document = json.loads(Path(path).read_text(encoding="utf-8"))
    return document, [peers.EngineRun(**run) for run in document["runs"]]


if __name__ == "__main__":
    doc = record()
    print(f"{REFERENCE}: " + ", ".join(f"{r['engine']} {r['absorbed_w']:.3f} ± {r['absorbed_stderr_w']:.3f} W"
                                       for r in doc["runs"]))
    sys.exit(0)
