"""The planner node's latency on a real ROS 2 graph: from the map message to the goal, against
the planner's own step time, over the S1 run.

``hqcnbv ros-sim --scene S1`` and ``hqcnbv ros --planner P`` run as separate processes in a
loopback-only network namespace (``unshare -n``; root, or ``unshare -rn``). For every view the
sim records the node's planning time (``plan_time_s``, from the node's status), the node's time
from receiving the map message (and pose) to publishing the goal (``ros_node_latency_s``: map
decoding and resampling, planning, the motion check, the goal and path messages), and the round
trip from the sim's publishing the map to its receiving the goal (``ros_latency_s``: both
transports and serialisations too). The node's overhead is its latency minus its step time;
the target is a median node overhead of at most 20 ms. The round trip's overhead is printed
beside it. The in-process ``explore()`` of the same planner and seed is the reference step
time, measured in the same run. The first step also holds the node's start (the sim publishes
before the node is up) and is reported apart.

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
    print(f"{'planner':14} {'steps':>5} {'in-process':>10} {'node step':>10} "
          f"{'node map->goal':>14} {'overhead':>9} {'round trip':>10} {'overhead':>9} "
          f"{'pose-equal':>10}  target (node overhead <= {TARGET_MS:g} ms)")
    med = statistics.median
    for name in args.planners.split(","):
        flags, planner, options = PLANNERS[name]
        ref = explore(load_scene("S1"), make_planner(planner, options), coverage_target=0.9,
                      seed=0)
        with tempfile.TemporaryDirectory(prefix="bench_ros_") as tmp:
            ros = _closed_loop(flags, Path(tmp))
        steps = ros.views[1:]
        plan = [v.plan_time_s for v in steps]
        node = [float(v.diagnostics["ros_node_latency_s"]) for v in steps]
        trip = [float(v.diagnostics["ros_latency_s"]) for v in steps]
        over = [a - b for a, b in zip(node, plan, strict=True)]
        trip_over = [a - b for a, b in zip(trip, plan, strict=True)]
        ref_step = med([v.plan_time_s for v in ref.views[1:]])
        equal = [(v.x, v.y, v.theta) for v in ros.views] == [(v.x, v.y, v.theta)
                                                              for v in ref.views]
        ok = med(over) * 1e3 <= TARGET_MS
        print(f"{name:14} {len(steps):5d} {1e3 * ref_step:7.1f} ms {1e3 * med(plan):7.1f} ms "
              f"{1e3 * med(node):11.1f} ms {1e3 * med(over):6.1f} ms {1e3 * med(trip):7.1f} ms "
              f"{1e3 * med(trip_over):6.1f} ms {str(equal):>10}  {'met' if ok else 'MISSED'}")
        print(f"{'':14} without the first step (the node's start): node overhead median "
              f"{1e3 * med(over[1:]):.1f} ms, max {1e3 * max(over[1:]):.1f} ms; round trip "
              f"overhead median {1e3 * med(trip_over[1:]):.1f} ms, max "
              f"{1e3 * max(trip_over[1:]):.1f} ms; first step round trip "
              f"{1e3 * trip_over[0]:.1f} ms")


if __name__ == "__main__":
    main()
