"""A random agent on the Gymnasium environment ``hqcnbv/Explore-v0``.

Samples uniform actions (normalised target poses) until each episode ends, and prints each
episode's return, coverage, path length and why it ended, then the steps per second::

    python examples/random_agent.py --scene S1 --episodes 3 --seed 0
    python examples/random_agent.py --scene S4 --planner random     # a planner as the policy
    python examples/random_agent.py --scene S2 --frames out/frames  # the last frame, as PNG

Needs the ``gym`` extra: ``pip install 'hqcnbv[gym]'``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import gymnasium as gym

import hqcnbv.envs  # registers hqcnbv/Explore-v0 (Gymnasium >= 1.0 finds no plugins itself)


def main(argv: list[str] | None = None) -> int:
    """Run the agent; returns the exit code."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scene", default="S1", help="scene name, scene/map YAML or ROS 2 bag")
    p.add_argument("--episodes", type=int, default=3, help="number of episodes")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--max-views", type=int, default=100, help="view budget per episode")
    p.add_argument("--path-cost", type=float, default=0.0, help="reward weight of the path")
    p.add_argument("--planner", default=None,
                   help="act with this registered planner instead of random actions")
    p.add_argument("--frames", type=Path, default=None,
                   help="folder to write each episode's last frame to (PNG)")
    args = p.parse_args(argv)

    env = gym.make(hqcnbv.envs.ENV_ID, scene=args.scene, max_views=args.max_views,
                   path_cost=args.path_cost,
                   render_mode="rgb_array" if args.frames is not None else None)
    env.action_space.seed(args.seed)
    policy = hqcnbv.envs.PlannerPolicy(args.planner) if args.planner else None
    steps = 0
    t0 = time.perf_counter()
    for k in range(args.episodes):
        obs, info = env.reset(seed=args.seed + k)
        if policy is not None:
            policy.reset(env)
        ret, done = 0.0, False
        while not done:
            action = policy(obs, info) if policy is not None else env.action_space.sample()
            obs, reward, terminated, truncated, info = env.step(action)
            ret += float(reward)
            steps += 1
            done = terminated or truncated
        print(f"episode {k}: {info['views']} views, return {ret:.4f}, coverage "
              f"{100 * info['coverage']:.1f} %, path {info['path_length']:.1f} units, "
              f"ended by {info['terminated_by']}")
        if args.frames is not None:
            from PIL import Image

            args.frames.mkdir(parents=True, exist_ok=True)
            Image.fromarray(env.render()).save(args.frames / f"episode{k}.png")
    elapsed = time.perf_counter() - t0
    print(f"{steps} steps in {elapsed:.2f} s: {steps / elapsed:.1f} steps/s")
    env.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
