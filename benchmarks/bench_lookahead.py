"""Issue 11's targets for the ``hqc`` planner's lookahead formulation (two views jointly).

Parts (``--parts``, all by default):

- ``tradeoff``: register size x layers x iterations -> median planning-step time on S1
  (statevector) and the share of steps whose decision equals the exact pair argmin, with
  greedy's step measured in the same run as the reference (the machine may be shared: read
  the ratio);
- ``energy16``: one energy evaluation of the 16-qubit register ansatz (2 x 8 qubits, 2 layers)
  on the statevector engine and on Aer, same parameters, in the same run (values compared);
- ``views``: views to 90 % and 95 % of the lookahead planner (default options) against the
  one-view objective planner, greedy, the exact pair argmin and random shots, paired by seed,
  mean differences with their 95 % bootstrap intervals (``--scenes``; ``genK`` adds the
  generated rooms scene of tuning seed ``TUNING_SEEDS.start + K``: development never reads
  a held-out scene);
- ``entangle``: inter-register entanglers against none between the registers ("intra") and
  none at all ("none"): the decision == exact pair argmin rate and views to 90 %, paired;
- ``smoke``: a short run on every paper scene and both shipped maps.

    python benchmarks/bench_lookahead.py --quick
    python benchmarks/bench_lookahead.py --parts views --seeds 10 --scenes S1,S2,S3,S4,gen
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from hqcnbv.experiments.bootstrap import Interval, mean_interval, paired_difference
from hqcnbv.experiments.splits import TUNING_SEEDS
from hqcnbv.loop import Episode, ExplorationEnv, rollout
from hqcnbv.planners import make_planner
from hqcnbv.quantum.diagonal import DiagonalCost
from hqcnbv.quantum.engines import make_engine
from hqcnbv.quantum.objectives import Expectation
from hqcnbv.quantum.registers import RegisterLayout, build_register_ansatz, code_layout
from hqcnbv.world import load_scene
from hqcnbv.world.generate import generate_scene
from hqcnbv.world.scenemodel import Scene

ROOT = Path(__file__).resolve().parent
MAPS = ROOT.parent / "tests" / "data" / "maps"
PARTS = ("tradeoff", "energy16", "views", "entangle", "smoke")
LOOKAHEAD: dict[str, Any] = {"formulation": "lookahead"}
ARMS: dict[str, tuple[str, dict[str, Any]]] = {
    "lookahead": ("hqc", LOOKAHEAD),
    "lookahead-exact": ("hqc", {**LOOKAHEAD, "objective": {"solver": "exact"}}),
    "lookahead-random-shots": ("hqc", {**LOOKAHEAD, "objective": {"solver": "random-shots"}}),
    "objective": ("hqc", {"formulation": "objective"}),
    "greedy": ("greedy", {}),
}
MAX_VIEWS = {"S1": 40, "S2": 40, "S3": 50, "S4": 100}


def scene_of(name: str) -> Scene:
    if (MAPS / f"{name}.yaml").exists():
        return load_scene(MAPS / f"{name}.yaml")
    if name.startswith("gen"):
        return generate_scene("rooms", TUNING_SEEDS[int(name[3:] or 0)])
    return load_scene(name)


def episode(scene: Scene, planner: str, options: dict[str, Any], seed: int,
            max_views: int) -> Episode:
    return rollout(ExplorationEnv(scene, max_views=max_views), make_planner(planner, options),
                   seed=seed)


def steps(ep: Episode) -> list[dict[str, Any]]:
    return [dict(v.diagnostics) for v in ep.views[1:] if "decision_is_argmin" in v.diagnostics]


def fmt(iv: Interval | None, digits: int = 2) -> str:
    return iv.fmt(digits, signed=True) if iv is not None else "n/a"


def views_to(ep: Episode, level: float) -> float:
    k = ep.views_to(level)
    return float(k) if k else math.nan


# -- parts ----------------------------------------------------------------------------------

def tradeoff(quick: bool, seeds: int) -> None:
    configs = [(3, 2, 2, 30), (4, 2, 2, 30), (4, 3, 1, 30), (4, 3, 2, 30), (4, 3, 3, 30),
               (5, 3, 1, 30), (5, 3, 2, 30), (5, 3, 2, 15)]
    if quick:
        configs = [(4, 2, 2, 30), (4, 3, 2, 30), (5, 3, 1, 30)]
    scene = load_scene("S1")
    ref = [v.plan_time_s for s in range(seeds) for v in episode(scene, "greedy", {}, s,
                                                                 12).views[1:]]
    g = statistics.median(ref)
    print(f"greedy step on S1 (reference): median {1e3 * g:.1f} ms")
    print("qubits  (pos+head) layers iters | median step [ms]  x greedy | decision = argmin")
    for pb, hb, layers, iters in configs:
        opts = {**LOOKAHEAD, "layers": layers, "iterations": iters,
                "lookahead": {"position_bits": pb, "heading_bits": hb}}
        ts: list[float] = []
        hits: list[bool] = []
        for s in range(seeds):
            ep = episode(scene, "hqc", opts, s, 12)
            ts += [v.plan_time_s for v in ep.views[1:]]
            hits += [d["decision_is_argmin"] for d in steps(ep)]
        med = statistics.median(ts)
        print(f"{2 * (pb + hb):>6}  2x({pb}+{hb})   {layers:>6} {iters:>5} | {1e3 * med:>15.1f}  "
              f"{med / g:>8.1f} | {np.mean(hits):.2f} ({len(hits)} steps)", flush=True)


def energy16(repeats: int = 5) -> None:
    reg = code_layout(5, 3)
    ans = build_register_ansatz(RegisterLayout((reg, reg)), entanglers="inter", layers=2)
    rng = np.random.default_rng(0)
    theta = rng.uniform(-np.pi, np.pi, ans.n_params)
    cost = DiagonalCost(rng.normal(size=1 << 16))
    out = {}
    for name in ("statevector", "aer"):
        prepared = make_engine(name, {}).prepare(ans, cost, rng=np.random.default_rng(1),
                                                 objective=Expectation())
        prepared.energies(theta[None, :])  # compile / transpile once
        t = time.perf_counter()
        for _ in range(repeats):
            e = float(np.asarray(prepared.energies(theta[None, :]))[0])
        out[name] = ((time.perf_counter() - t) / repeats, e)
    sv, aer = out["statevector"], out["aer"]
    print(f"16 qubits, 2 layers, {ans.n_params} parameters: statevector {1e3 * sv[0]:.1f} ms, "
          f"aer {1e3 * aer[0]:.1f} ms per energy (aer / statevector {aer[0] / sv[0]:.1f}x); "
          f"energies {sv[1]:.6f} vs {aer[1]:.6f}")


def compare(arms: dict[str, tuple[str, dict[str, Any]]], scenes: list[str], seeds: int,
            base: str) -> dict[str, dict[str, dict[int, float]]]:
    """Per arm and metric, the values by (scene, seed) run index; prints the paired
    differences of every arm against ``base``."""
    vals: dict[str, dict[str, dict[int, float]]] = {a: {"v90": {}, "v95": {}, "rate": {}}
                                                    for a in arms}
    for si, name in enumerate(scenes):
        scene = scene_of(name)
        mv = MAX_VIEWS.get(name, 60)
        for seed in range(seeds):
            run = si * 1000 + seed
            for arm, (planner, opts) in arms.items():
                ep = episode(scene, planner, opts, seed, mv)
                st = steps(ep)
                vals[arm]["v90"][run] = views_to(ep, 0.90)
                vals[arm]["v95"][run] = views_to(ep, 0.95)
                if st and arm.startswith("lookahead"):
                    vals[arm]["rate"][run] = float(np.mean([d["decision_is_argmin"]
                                                            for d in st]))
                print(f"  {name} seed {seed} {arm}: views to 90 % {vals[arm]['v90'][run]}, "
                      f"95 % {vals[arm]['v95'][run]}", flush=True)
    for arm in arms:
        line = [f"{arm:>24}: views90 {fmt(mean_interval(vals[arm]['v90']), 1)}",
                f"views95 {fmt(mean_interval(vals[arm]['v95']), 1)}"]
        if vals[arm]["rate"]:
            line.append(f"decision=argmin {fmt(mean_interval(vals[arm]['rate']))}")
        if arm != base:
            line.append(f"| {base} - {arm}: views90 "
                        f"{fmt(paired_difference(vals[base]['v90'], vals[arm]['v90']), 1)}, "
                        f"views95 "
                        f"{fmt(paired_difference(vals[base]['v95'], vals[arm]['v95']), 1)}")
            if vals[arm]["rate"] and vals[base]["rate"]:
                line.append("rate " + fmt(paired_difference(vals[base]["rate"],
                                                            vals[arm]["rate"])))
        print(", ".join(line))
    return vals


def smoke() -> None:
    for name in ("S1", "S2", "S3", "S4", "depot", "tb3_sandbox"):
        t = time.perf_counter()
        ep = episode(scene_of(name), "hqc", LOOKAHEAD, 0, 6)
        falls = sum(v.fallback for v in ep.views)
        print(f"  {name}: 6 views, coverage {100 * ep.views[0].coverage:.1f} -> "
              f"{100 * ep.final_coverage:.1f} %, fallbacks {falls}, "
              f"{time.perf_counter() - t:.1f} s", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--parts", default=",".join(PARTS))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--scenes", default="S1,S2,S3,S4,gen0,gen1")
    ap.add_argument("--quick", action="store_true", help="2 seeds, S1 only, fewer configs")
    a = ap.parse_args()
    parts = a.parts.split(",")
    seeds = 2 if a.quick else a.seeds
    scenes = ["S1"] if a.quick else a.scenes.split(",")
    print("absolute times are from a possibly loaded machine: read the ratios")
    if "tradeoff" in parts:
        print("\n== tradeoff (S1, statevector) ==")
        tradeoff(a.quick, min(seeds, 3))
    if "energy16" in parts:
        print("\n== energy evaluation at 16 qubits ==")
        energy16()
    if "views" in parts:
        print(f"\n== views to 90/95 % ({', '.join(scenes)}; {seeds} seeds) ==")
        compare(ARMS, scenes, seeds, "lookahead")
    if "entangle" in parts:
        print(f"\n== entanglers ({', '.join(scenes)}; {seeds} seeds) ==")
        arms = {f"lookahead-{e}": ("hqc", {**LOOKAHEAD, "lookahead": {"entanglers": e}})
                for e in ("inter", "intra", "none")}
        compare(arms, scenes, seeds, "lookahead-inter")
    if "smoke" in parts:
        print("\n== smoke: every paper scene and both shipped maps ==")
        smoke()


if __name__ == "__main__":
    main()
