"""The team experiment's claims: one team planner's makespan to a coverage level below
another's at each team size, pooled over scenes with the cluster bootstrap
(:func:`shorter_makespan`)."""

from __future__ import annotations

from hqcnbv.experiments.bootstrap import excludes_zero
from hqcnbv.experiments.claims.rules import Check, ClaimData, ClaimSpec, Finding
from hqcnbv.experiments.experiment_table import team_label
from hqcnbv.experiments.team import makespan_difference

__all__ = ["shorter_makespan"]


def shorter_makespan(d: ClaimData, spec: ClaimSpec) -> Finding:
    """Per team size: the first arm's makespan to ``level`` below the second's.

    Notes
    -----
    ``targets["robots"]`` lists the team sizes ``K`` and ``targets["level"]`` the coverage
    level; ``targets["first_at"]``, when given, maps a team size to the arm compared at it in
    place of the first arm (joint-exact's brute force ends at ``K b = 24``, so at 8 robots
    joint-anneal stands in). One check per ``K``: the cluster-bootstrap 95 % interval of the
    mean over scenes of the paired differences (pairs both arms brought to the level,
    :func:`~hqcnbv.experiments.team.makespan_difference`) below 0. A context row per ``K``
    gives how many runs of each arm reached the level.
    """
    first, second = spec.arms[:2]
    level = float(spec.targets["level"])
    swap = {int(k): str(v) for k, v in (spec.targets.get("first_at") or {}).items()}
    checks, parts, values = [], [], {}
    for k in spec.targets["robots"]:
        a_name = swap.get(int(k), first)
        a, b = team_label(a_name, int(k)), team_label(second, int(k))
        iv = makespan_difference(d.results, d.experiment, a, b, spec.scenes, level)
        text = ("fewer than 2 scenes with a pair" if iv is None
                else f"diff {iv.fmt(1, signed=True)}, {iv.n} scenes")
        reach = []
        for label in (a, b):
            runs = [r for s in spec.scenes for r in d.runs(label, s)]
            hit = sum(1 for r in runs if r.makespan_to(level) is not None)
            reach.append(f"{label} {hit}/{len(runs)}")
        checks.append(Check(f"K = {k}: {a}'s makespan to {100 * level:g} % below {b}'s",
                            excludes_zero(iv, -1), f"{a} - {b} {text}",
                            "cluster-bootstrap 95 % CI (scenes resampled, seeds within them) "
                            "< 0, pairs both reached the level"))
        checks.append(Check(f"K = {k}: runs reaching {100 * level:g} %", None,
                            "; ".join(reach), "context", context=True))
        parts.append(f"K = {k} ({a}) {text}")
        values[str(k)] = None if iv is None else iv.to_dict()
    return f"{first} - {second}, makespan to {100 * level:g} %: " + "; ".join(parts), checks, \
        values
