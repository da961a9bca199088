"""The planner node's latency on a real ROS 2 graph: from the map message to the goal, against
the planner's own step time, over the S1 run.

``hqcnbv ros-sim --scene S1`` and ``hqcnbv ros --planner P`` run as separate processes in a
loopback-only network namespace (``unshare -n``; root, or ``unshare -rn``). The sim records,
for every view, the time from publishing its map and pose to receiving the goal
(``ros_latency_s``: both transports, the node's decoding, planning, motion check and
publishing) and the node's planning time for it (``plan_time_s``, from the node's status). The
overhead is their difference; the target is a median overhead of at most 20 ms. The in-process
``explore()`` of the same planner and seed is the reference for the step time, measured in
the same run. The first step also holds the node's start (the sim publishes before the node
is up) and is reported apart.

Run: ``.venv/bin/python benchmarks/bench_ros.py [--planners greedy,hqc-objective]``
"""

from __future__ import annotations

import argparse
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from hqcnbv.loop import Episode, explore
from hqcnbv.planners import make_planner
from hqcnbv.world import load_scene

PLANNERS = {
    "greedy": (["--planner", "greedy"], "greedy", {}),
    "hqc-objective": (["--planner", "hqc", "--formulation", "objective"], "hqc",
                      {"formulation": "objective"}),
}
TARGET_MS = 20.0


def _closed_loop(flags: list[str], tmp: Path) -> Episode:
    py = shlex.quote(sys.executable)
    sim = f"{py} -m hqcnbv.cli.main ros-sim --scene S1 --coverage 0.9 --out sim"
    node = f"{py} -m hqcnbv.cli.main ros {' '.join(flags)} --seed 0 --coverage 1.0"
    script = (f"ip link set lo up; cd {shlex.quote(str(tmp))}; "
              f"timeout 300 {sim} > sim.out 2> sim.err & SIM=$!; "
              f"timeout -s INT 300 {node} > node.out 2> node.err & NODE=$!; "
              "wait $SIM; kill -INT $NODE; wait $NODE; true")
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               RMW_IMPLEMENTATION="rmw_fastrtps_cpp", ROS_LOG_DIR=str(tmp / "roslog"),
               OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    for unshare in (["unshare", "-n"], ["unshare", "-rn"]):
        r = subprocess.run([*unshare, "bash", "-c", script], env=env, capture_output=True,
                           text=True)
        if (tmp / "sim" / "episode.json").is_file():
            return Episode.load(tmp / "sim" / "episode.json")
    raise SystemExit(f"the closed loop did not finish: {r.stderr}\n"
                     f"{(tmp / 'sim.err').read_text() if (tmp / 'sim.err').exists() else ''}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planners", default=",".join(PLANNERS))
    args = ap.parse_args()
    print(f"{'planner':14} {'steps':>5} {'in-process step':>16} {'node step':>10} "
          f"{'map->goal':>10} {'overhead':>9} {'first step':>11} {'pose-equal':>10}  target")
    for name in args.planners.split(","):
        flags, planner, options = PLANNERS[name]
        ref = explore(load_scene("S1"), make_planner(planner, options), coverage_target=0.9,
                      seed=0)
        with tempfile.TemporaryDirectory(prefix="bench_ros_") as tmp:
            ros = _closed_loop(flags, Path(tmp))
        steps = ros.views[1:]
        latency = [float(v.diagnostics["ros_latency_s"]) for v in steps]
        plan = [v.plan_time_s for v in steps]
        over = [a - b for a, b in zip(latency, plan, strict=True)]
        med = statistics.median
        ref_step = med([v.plan_time_s for v in ref.views[1:]])
        equal = [(v.x, v.y, v.theta) for v in ros.views] == [(v.x, v.y, v.theta)
                                                              for v in ref.views]
        ok = med(over) * 1e3 <= TARGET_MS
        print(f"{name:14} {len(steps):5d} {1e3 * ref_step:13.1f} ms {1e3 * med(plan):7.1f} ms "
              f"{1e3 * med(latency):7.1f} ms {1e3 * med(over):6.1f} ms {1e3 * over[0]:8.1f} ms "
              f"{str(equal):>10}  {'met' if ok else 'MISSED'} (<= {TARGET_MS:g} ms)")
        rest = over[1:]
        if rest:
            print(f"{'':14} overhead without the first step: median {1e3 * med(rest):.1f} ms, "
                  f"max {1e3 * max(rest):.1f} ms; node step / in-process step "
                  f"{med(plan) / ref_step:.2f}")


if __name__ == "__main__":
    main()
