"""Trace groups of lamps separately and add them up: per-component results (direct / diffuse,
fixture by fixture) at no loss of accuracy in the sum.

Each group is traced as the same meshes with only its lamps, with photons in proportion to its
share of the emitted power (each photon then carries the same power, as in a joint trace: the
sum has the same variance as one trace of all lamps, minus the lamp-choice noise) and its own
seed, so the groups are independent and their variances add (core/results/result_sum.py).
"""

from __future__ import annotations

from ..core.errors import InputError
from ..core.results.result_sum import sum_results
from ..core.geometry.scene import Scene
from ..core.settings import MAX_SEED, SpectralGrid

_SEED_STEP = 0x9E3779B97F4A7C15  # golden-ratio increment (Steele, Lea & Flood 2014): distinct streams


def lamp_groups(scene: Scene, components) -> dict[str, list]:
    """``components``: "lamps" (one per lamp, by name) or a dict name → lamp names."""
    by_name = {}
    for lamp in scene.lamps:
        if lamp.name in by_name:
            raise InputError(f"components need unique lamp names: {lamp.name!r} appears twice")
        by_name[lamp.name] = lamp
    if components == "lamps":
        return {name: [lamp] for name, lamp in by_name.items()}
    if not isinstance(components, dict) or not components:
        raise InputError(f"components must be 'lamps' or a dict of name -> lamp names, got {components!r}")
    groups, used = {}, set()
    for group, names in components.items():
        names = [names] if isinstance(names, str) else list(names)
        missing = [n for n in names if n not in by_name]
        if missing:
            raise InputError(f"component {group!r}: no lamp named {', '.join(map(repr, missing))} "
                             f"(lamps: {', '.join(map(repr, by_name))})")
        twice = used.intersection(names)
        if twice:
            raise InputError(f"component {group!r}: lamp {sorted(twice)[0]!r} is already in another component")
        used.update(names)
        groups[group] = [by_name[n] for n in names]
    left = [n for n in by_name if n not in used]
    if left:
        raise InputError(f"components leave out lamp {', '.join(map(repr, left))}: every lamp must be in one")
    return groups


def trace_components(scene: Scene, components, trace, *, photons=None, seed=1, wavelengths=(300, 800, 5),
                     **options):
    """Run ``trace`` (gpu.tracer.trace) once per lamp group and return the summed result, with
    ``result.components`` holding each group's own result. A time limit is shared equally; a
    target error applies to each group (the sum's relative error is then at most the target)."""
    scene.check_traceable()
    groups = lamp_groups(scene, components)
    grid = SpectralGrid.coerce(wavelengths)
    bounds = scene.bounds()
    power = {g: sum(float(lamp.bucket_power_w(grid, bounds).sum()) for lamp in lamps) for g, lamps in groups.items()}
    total = sum(power.values())
    dark = [g for g, p in power.items() if p <= 0.0]
    if dark:
        raise InputError(f"component {dark[0]!r} emits no power in {grid.start_nm:g}-{grid.end_nm:g} nm")
    if options.get("time_limit") is not None:  # the run's limit, shared equally between the groups
        options = dict(options, time_limit=options["time_limit"] / len(groups))
    parts = {}
    for i, (group, lamps) in enumerate(groups.items()):
        sub = scene.with_lamps(lamps)
        n = None if photons is None else max(int(round(photons * power[group] / total)), 64)
        parts[group] = trace(sub, photons=n, seed=(seed + i * _SEED_STEP) % (MAX_SEED + 1),
                             wavelengths=grid, **options)
    return sum_results(parts)
