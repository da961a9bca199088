"""The two-stage (cluster) bootstrap: scenes are the unit, seeds nested in them."""

from __future__ import annotations

import numpy as np

from hqcnbv.experiments.bootstrap import cluster_paired_difference, paired_difference


def test_identical_seeds_do_not_shrink_the_interval() -> None:
    # 14 scenes whose 10 seeds are identical runs: 140 "pairs" but 14 replicates
    rng = np.random.default_rng(0)
    effect = rng.normal(-1.0, 2.0, size=14)
    a = {f"s{k}": [float(e)] * 10 for k, e in enumerate(effect)}
    b = {f"s{k}": [0.0] * 10 for k in range(14)}
    cl = cluster_paired_difference(a, b)
    pooled = paired_difference([v for k in sorted(a) for v in a[k]],
                               [v for k in sorted(b) for v in b[k]])
    assert cl is not None and pooled is not None and cl.n == 14
    assert abs(cl.estimate - effect.mean()) < 1e-12
    # the naive interval over 140 pairs is about sqrt(10) times too narrow
    assert (cl.high - cl.low) > 2.5 * (pooled.high - pooled.low)
    # and the cluster interval matches a bootstrap over the 14 scene means
    per_scene = paired_difference(list(effect), [0.0] * 14)
    assert per_scene is not None
    assert abs((cl.high - cl.low) - (per_scene.high - per_scene.low)) < 0.15 * (
        per_scene.high - per_scene.low)


def test_needs_two_scenes_and_is_deterministic() -> None:
    assert cluster_paired_difference({"a": [1.0, 2.0]}, {"a": [0.0, 0.0]}) is None
    a = {"a": [1.0, 2.0, 3.0], "b": [0.5, 0.0, 1.0], "c": [2.0, 2.5, 1.5]}
    b = {"a": [0.0] * 3, "b": [0.0] * 3, "c": [0.0] * 3}
    assert cluster_paired_difference(a, b) == cluster_paired_difference(a, b)
