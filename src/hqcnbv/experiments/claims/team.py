"""The team experiment's claims: one team planner's makespan to a coverage level below
another's at each team size, pooled over scenes with the cluster bootstrap
(:func:`shorter_makespan`)."""

from __future__ import annotations

from hqcnbv.experiments.bootstrap import excludes_zero
from hqcnbv.experiments.claims.rules import Check, ClaimData, ClaimSpec, Finding
from hqcnbv.experiments.team import makespan_difference

__all__ = ["shorter_makespan"]


def shorter_makespan(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per pair of arms: the first's makespan to ``level`` below the second's.

    Notes
    -----
    ``spec.arms`` lists pairs, flat: ``(first_1, second_1, first_2, second_2, ...)``, one
    pair per team size (``Coordinated-K2, Independent-K2, ...``); ``targets["level"]`` is the
    coverage level. One check per pair: the cluster-bootstrap 95 % interval of the mean over
    scenes of the paired differences (pairs both arms brought to the level,
    :func:`~hqcnbv.experiments.team.makespan_difference`) below 0. A context row per pair
    gives how many runs of each arm reached the level.
    """
    level = float(spec.targets["level"])
    checks, parts, values = [], [], {}
    for a, b in zip(spec.arms[::2], spec.arms[1::2], strict=True):
        iv = makespan_difference(d.results, d.experiment, a, b, spec.scenes, level)
        text = ("fewer than 2 scenes with a pair" if iv is None
                else f"diff {iv.fmt(1, signed=True)}, {iv.n} scenes")
        reach = []
        for label in (a, b):
            runs = [r for s in spec.scenes for r in d.runs(label, s)]
            hit = sum(1 for r in runs if r.makespan_to(level) is not None)
            reach.append(f"{label} {hit}/{len(runs)}")
        checks.append(Check(f"{a}'s makespan to {100 * level:g} % below {b}'s",
                            excludes_zero(iv, -1), f"{a} - {b} {text}",
                            "cluster-bootstrap 95 % CI (scenes resampled, seeds within them) "
                            "< 0, pairs both reached the level"))
        checks.append(Check(f"runs reaching {100 * level:g} %", None, "; ".join(reach),
                            "context", context=True))
        parts.append(f"{a} - {b} {text}")
        values[f"{a}|{b}"] = None if iv is None else iv.to_dict()
    return f"makespan to {100 * level:g} %: " + "; ".join(parts), checks, values
