"""Where the time of a team round of ``hqc --formulation team`` goes: candidates, cost terms,
solve, controls, reference, proposals, the union-gain report and the rest, per round (median
over the rounds after the start) at ``K b = 12`` (2 x 6) and ``20`` (4 x 5) on S4 and the
tuning scenes (T1-T3; never a held-out scene).

With ``--against REV`` the same measurement is made on the package at git revision ``REV``
(extracted to a temporary directory) in the same run, the two alternating, so that the
shared machine's load falls on both alike: read the ratio, not the absolute times. Each
measurement is a fresh process (``--worker``) that first runs one short warm-up episode (the
numba kernels' compile) and then the timed episode.

Run: ``python benchmarks/bench_team_round.py --scenes S4 T1 --sizes 12 --rounds 6 --against
main`` (``--sizes 20 --rounds 2`` for the 20-qubit round; it takes about a minute a round).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SIZES = {12: (2, 4, 2), 16: (4, 2, 2), 20: (4, 3, 2)}
PARTS = ("candidates", "cost_terms", "solve", "controls", "reference", "proposals", "report")


def _scene(name: str) -> Any:
    from hqcnbv.world import load_scene

    if name in ("S1", "S2", "S3", "S4"):
        return load_scene(name)
    if name in ("T1", "T2", "T3"):
        return load_scene(str(ROOT / "benchmarks" / "tuning_scenes" / f"{name}.yaml"))
    raise SystemExit(f"{name!r}: only S1-S4 and the tuning scenes T1-T3")


def worker(scene: str, size: int, rounds: int, iterations: int) -> dict[str, Any]:
    """One timed episode's per-round split [s] (this process's package)."""
    import hqcnbv.planners.team.hqcteam as hqcteam
    import hqcnbv.planners.team.planner as planner_mod
    from hqcnbv.loop import explore_team
    from hqcnbv.planners import make_planner
    from hqcnbv.planners.team.cost import TeamCost

    k, pb, hb = SIZES[size]
    acc: dict[str, float] = dict.fromkeys(PARTS, 0.0)

    def timed(fn: Callable[..., Any], part: str) -> Callable[..., Any]:
        def run(*args: Any, **kw: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kw)
            finally:
                acc[part] += time.perf_counter() - t0
        return run

    # the controls run inside the planner's solve: their time is moved from "solve" to
    # "controls" (solve_random is called only by the controls when the solver is the circuit)
    solve_random = hqcteam.solve_random

    def controls(*args: Any, **kw: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return solve_random(*args, **kw)
        finally:
            dt = time.perf_counter() - t0
            acc["controls"] += dt
            acc["solve"] -= dt

    planner_mod.robot_candidates = timed(planner_mod.robot_candidates, "candidates")
    planner_mod.build_team_cost = timed(planner_mod.build_team_cost, "cost_terms")
    planner_mod.round_reference = timed(planner_mod.round_reference, "reference")
    for cls, name, part in ((planner_mod.JointPlanner, "_proposal", "proposals"),
                            (hqcteam.TeamCircuitPlanner, "solve", "solve"),
                            (TeamCost, "union_gain", "report"),
                            (TeamCost, "pairwise_gain", "report")):
        setattr(cls, name, timed(getattr(cls, name), part))
    hqcteam.solve_random = controls

    def planner() -> Any:
        return make_planner("hqc", {"formulation": "team", "iterations": iterations,
                                    "team": {"position_bits": pb, "heading_bits": hb}})

    sc = _scene(scene)
    explore_team(sc, make_planner("hqc", {"formulation": "team", "iterations": 1, "team": {
        "position_bits": pb, "heading_bits": hb}}), robots=k, max_views=2, seed=0)
    rows: list[dict[str, float]] = []
    last = dict(acc)

    def callback(i: int, coverage: float) -> None:
        if i == 0:
            last.update(acc)
            return
        rows.append({p: acc[p] - last[p] for p in PARTS})
        last.update(acc)

    ep = explore_team(sc, planner(), robots=k, max_views=rounds + 1, seed=0, callback=callback)
    assert ep.team is not None
    out = []
    for row, rnd in zip(rows, ep.team.rounds[1:], strict=False):
        d = rnd.diagnostics
        if "timings" not in d:
            continue
        row["round"] = rnd.plan_time_s  # type: ignore[attr-defined]
        row["other"] = rnd.plan_time_s - sum(row[p] for p in PARTS)
        row["cost"] = d["cost"]
        row["gap"] = d["gap"]
        out.append(row)
    return {"rounds": out}


def _extract(rev: str, into: Path) -> Path:
    """``src`` of git revision ``rev`` under ``into``."""
    tar = into / "src.tar"
    with open(tar, "wb") as fh:
        subprocess.run(["git", "-C", str(ROOT), "archive", rev, "src"], check=True, stdout=fh)
    with tarfile.open(tar) as t:
        t.extractall(into, filter="data")
    return into / "src"


def _measure(src: Path, scene: str, size: int, rounds: int, iterations: int
             ) -> list[dict[str, float]]:
    env = {**os.environ, "PYTHONPATH": str(src)}
    cmd = [sys.executable, __file__, "--worker", scene, str(size), str(rounds),
           str(iterations)]
    res = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env, cwd=ROOT)
    return list(json.loads(res.stdout.strip().splitlines()[-1])["rounds"])


def _median(rows: list[dict[str, float]], key: str) -> float:
    return statistics.median(r[key] for r in rows) if rows else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenes", nargs="+", default=["S4", "T1"])
    ap.add_argument("--sizes", nargs="+", type=int, default=[12], choices=sorted(SIZES))
    ap.add_argument("--rounds", type=int, default=6, help="timed rounds per episode")
    ap.add_argument("--iterations", type=int, default=30, help="Adam steps (the default 30)")
    ap.add_argument("--repeats", type=int, default=1, help="episodes per arm")
    ap.add_argument("--against", default=None, help="git revision to compare with")
    ap.add_argument("--worker", nargs=4, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        scene, size, rounds, iterations = args.worker
        print(json.dumps(worker(scene, int(size), int(rounds), int(iterations))))
        return
    with tempfile.TemporaryDirectory() as tmp:
        arms = {"this": ROOT / "src"}
        if args.against:
            arms[args.against] = _extract(args.against, Path(tmp))
        for scene in args.scenes:
            for size in args.sizes:
                k, pb, hb = SIZES[size]
                got: dict[str, list[dict[str, float]]] = {a: [] for a in arms}
                for _ in range(args.repeats):
                    for arm, src in arms.items():  # alternating: the same load on both
                        got[arm] += _measure(src, scene, size, args.rounds, args.iterations)
                print(f"\n{scene}, K x b = {k} x {pb + hb} = {size} qubits, {args.iterations} "
                      f"Adam steps: median per round [s] over {args.rounds} rounds x "
                      f"{args.repeats} episodes")
                cols = ("round", *PARTS, "other")
                print("  " + "arm".ljust(10) + "".join(c.rjust(12) for c in cols))
                for arm, rows in got.items():
                    print("  " + arm.ljust(10)
                          + "".join(f"{_median(rows, c):12.4f}" for c in cols))
                if args.against:
                    base, this = got[args.against], got["this"]
                    print("  " + "ratio".ljust(10) + "".join(
                        f"{_median(base, c) / max(_median(this, c), 1e-9):11.2f}x"
                        for c in cols) + f"   ({args.against} / this)")
                    same = ([(r["cost"], r["gap"]) for r in base]
                            == [(r["cost"], r["gap"]) for r in this])
                    print(f"  the same J and gap every round in both arms: {same}")


if __name__ == "__main__":
    main()
