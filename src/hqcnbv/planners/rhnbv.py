"""The ``rhnbv`` planner: receding-horizon next-best-view, a 2D port of ethz-asl/nbvplanner
(Bircher et al., "Receding Horizon Next-Best-View Planner for 3D Exploration", ICRA 2016).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hqcnbv.foundation.limits import check_count
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_bool, check_int, check_positive
from hqcnbv.motion.model import MotionModel
from hqcnbv.planners.base import Observation, PlanningContext, Proposal
from hqcnbv.planners.gain import view_gain
from hqcnbv.world.grid import OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose, wrap_angle

__all__ = ["RhnbvOptions", "RhnbvPlanner", "RrtTree", "branch_gain"]

log = logging.getLogger(__name__)


def branch_gain(parent_gain: float, node_gain: float, distance: float, lam: float) -> float:
    """nbvplanner's branch gain ``G(p) + g * exp(-lam * d)``.

    Parameters
    ----------
    parent_gain : float
        Branch gain of the parent node [cells].
    node_gain : float
        The node's own view gain [cells].
    distance : float
        Path length from the root to the node along the tree [units].
    lam : float
        Degressive coefficient [1/units].
    """
    return float(parent_gain + node_gain * math.exp(-lam * distance))


@dataclass(frozen=True)
class RhnbvOptions(OptionsMixin):
    """Options of the ``rhnbv`` planner (nbvplanner's parameter names in brackets).

    Parameters
    ----------
    extension_range : float
        Maximum edge length [units] (``nbvp/tree/extension_range``); see Notes.
    degressive_coeff : float
        ``lambda`` of the branch gain [1/units] (``nbvp/gain/degressive_coeff``).
    initial_iterations : int
        Minimum number of tree nodes per plan (``nbvp/tree/initial_iterations``; 15 in the
        code default and ``area_exploration.yaml``).
    cutoff_iterations : int
        Nodes without gain after which the planner reports done
        (``nbvp/tree/cuttoff_iterations``).
    zero_gain : float
        Gain threshold [cells]: a branch counts as informative above it (``nbvp/gain/zero``).
    overshoot : float
        Extra length [units] beyond each new node that must also be valid
        (``system/bbx/overshoot``, 0.5 m in nbvplanner for the MAV's braking); 0 by default
        because our robot stops exactly at the node and the loop validates only the edge.
    failure_factor : int
        Sampling attempts allowed per tree node before returning to the previous viewpoint
        (nbvplanner's hard-coded 1000).
    reinsert_branch : bool
        Reinsert the remainder of the previous best branch (nbvplanner always does).
    initial_turns : int, optional
        Turns in place before the first plan (nbvplanner's initialization motion); ``None``:
        ``ceil(2*pi / fov) - 1``, enough for the views to cover every heading.

    Notes
    -----
    Units: nbvplanner's configurations (``exploration.yaml``) use ``extension_range`` 1.0 m with a
    gain range of 2.0 m (``area_exploration.yaml``: 1.0 m with 5.0 m), i.e. an edge of 1/2 to 1/5
    of the sensor reach, and a degressive coefficient of 0.5 per metre. The camera reaches 8
    units, so the default extension range is half the reach, 4 units: one edge moves the camera
    as far, relative to what it sees, as nbvplanner's. ``degressive_coeff`` stays 0.5 [1/units]
    (nbvplanner's configured value; its code default is 0.25); ``degressive_coeff *
    extension_range`` is then 2 instead of nbvplanner's 0.5, so the default favours shorter moves
    more strongly than the original; ``degressive_coeff=0.125`` keeps nbvplanner's product.
    """

    extension_range: float = 4.0
    degressive_coeff: float = 0.5
    initial_iterations: int = 15
    cutoff_iterations: int = 200
    zero_gain: float = 0.0
    overshoot: float = 0.0
    failure_factor: int = 1000
    reinsert_branch: bool = True
    initial_turns: int | None = None

    def __post_init__(self) -> None:
        if self.initial_turns is not None:
            check_int(self.initial_turns, "initial_turns", minimum=0)
        check_positive(self.extension_range, "extension_range")
        check_positive(self.degressive_coeff, "degressive_coeff", allow_zero=True)
        check_positive(self.zero_gain, "zero_gain", allow_zero=True)
        check_positive(self.overshoot, "overshoot", allow_zero=True)
        for name in ("initial_iterations", "cutoff_iterations"):
            check_count(getattr(self, name), name, minimum=1, limit="max_iterations")
        check_count(self.failure_factor, "failure_factor", minimum=1)
        check_int(self.cutoff_iterations, "cutoff_iterations", minimum=self.initial_iterations)
        check_bool(self.reinsert_branch, "reinsert_branch")


class RrtTree:
    """The tree of one plan: node poses, parents, path lengths, own and branch gains.

    Node 0 is the root. Nodes are stored in growing arrays so that the nearest-node query is
    one vectorised distance computation.

    Parameters
    ----------
    root : Pose
        The root pose.
    zero_gain : float
        Branch gain of the root and threshold of :attr:`gain_found` [cells].
    lam : float
        Degressive coefficient [1/units].
    """

    def __init__(self, root: Pose, *, zero_gain: float = 0.0, lam: float = 0.5):
        self.zero_gain = float(zero_gain)
        self.lam = float(lam)
        self._xy = np.empty((64, 2))
        self._xy[0] = (root.x, root.y)
        self.theta: list[float] = [float(root.theta)]
        self.parent: list[int] = [-1]
        self.distance: list[float] = [0.0]
        self.node_gain: list[float] = [0.0]
        self.value: list[float] = [self.zero_gain]
        self.best = -1
        self.best_value = self.zero_gain

    def __len__(self) -> int:
        return len(self.parent)

    @property
    def gain_found(self) -> bool:
        """Whether some branch gain exceeds the zero-gain threshold."""
        return self.best_value > self.zero_gain

    def position(self, i: int) -> tuple[float, float]:
        """Position of node ``i`` [units]."""
        return (float(self._xy[i, 0]), float(self._xy[i, 1]))

    def pose(self, i: int) -> Pose:
        """Pose of node ``i``."""
        x, y = self.position(i)
        return Pose(x, y, self.theta[i])

    def nearest(self, x: float, y: float) -> int:
        """Index of the node nearest to ``(x, y)`` (first one on ties)."""
        n = len(self)
        d = self._xy[:n] - (x, y)
        return int(np.argmin(np.einsum("ij,ij->i", d, d)))

    def add(self, x: float, y: float, theta: float, parent: int, node_gain: float) -> int:
        """Add a node under ``parent`` with its own gain; return its index.

        Its path length is the parent's plus the edge length, and its branch gain follows
        :func:`branch_gain`. The best node changes only on a strictly larger branch gain.
        """
        n = len(self)
        if n == self._xy.shape[0]:
            self._xy = np.concatenate([self._xy, np.empty_like(self._xy)])
        px, py = self._xy[parent]
        dist = self.distance[parent] + math.hypot(x - px, y - py)
        value = branch_gain(self.value[parent], node_gain, dist, self.lam)
        self._xy[n] = (x, y)
        self.theta.append(float(theta))
        self.parent.append(int(parent))
        self.distance.append(dist)
        self.node_gain.append(float(node_gain))
        self.value.append(value)
        if value > self.best_value:
            self.best_value = value
            self.best = n
        return n

    def branch(self, i: int) -> list[int]:
        """Nodes from the root's child down to node ``i`` (the root excluded)."""
        out: list[int] = []
        while i > 0:
            out.append(i)
            i = self.parent[i]
        return out[::-1]


class RhnbvPlanner:
    """Receding-horizon NBV (nbvplanner) on the robot's 2D map.

    Attributes
    ----------
    tree : RrtTree or None
        The tree of the last plan (for inspection and plotting).
    memory : list of Pose
        The remainder of the last best branch (shallowest first), reinserted next plan.
    history : list of Pose
        Roots of the executed edges (nbvplanner's ``history_``).

    Notes
    -----
    As implemented in ``nbvplanner/src/rrt.cpp`` and ``nbvplanner/include/nbvplanner/nbvp.hpp``.
    Each call grows a rapidly-exploring random tree rooted at the current pose in *known free*
    space of the robot's map ``M``:

    1. The remainder of the previous best branch is reinserted first (``RrtTree::initialize``):
       each stored node, from the shallowest to the deepest, is attached to its nearest node of
       the new tree, clipped to the extension range, re-validated against the updated map and
       given a freshly computed gain.
    2. Then the tree grows (``RrtTree::iterate``): a sample uniform in the area (nbvplanner
       samples a ball around the root whose radius is the area's diagonal and rejects samples
       outside the bounds shrunk by half the robot's box, which is uniform in the shrunk area),
       the nearest node by position, a new position at most ``extension_range`` from it, the edge
       validated with the loop's own rule (:meth:`MotionModel.segment_is_valid`), and a random
       yaw.
    3. The branch gain of a node ``n`` with parent ``p`` is
       ``G(n) = G(p) + g(n) * exp(-lambda * d(n))``, ``d(n)`` the path length from the root along
       the tree and ``g(n)`` the number of unknown cells its camera would see
       (:func:`hqcnbv.planners.gain.view_gain`: known occupied cells occlude, unknown cells do
       not, as ``OctomapManager::getVisibility(..., stop_at_unknown_cell=false)``). The root's
       ``G`` is the zero-gain threshold.
    4. Growth continues while no branch gain exceeds the zero-gain threshold or fewer than
       ``initial_iterations`` nodes were added; once more than ``cutoff_iterations`` nodes exist
       without gain, the planner reports that nothing is left (``Proposal(done=True)``;
       nbvplanner shuts down). After ``failure_factor * (nodes + 1)`` sampling attempts it returns
       to the previous viewpoint (``getPathBackToPrevious``).
    5. Only the first edge of the best branch is executed (``getBestEdge``); the rest of the
       branch is memorised for the next tree (``memorizeBestBranch``).
    6. Before the first plan, the *initialization motion* of nbvplanner's ``exploration.cpp``
       ("necessary that the known free space allows the planning of initial paths"): the robot
       turns in place, one view per turn, until its views have covered every heading
       (``initial_turns``; by default ``ceil(2*pi / fov) - 1`` turns of ``2*pi / (turns + 1)``).
       Without it, a camera of less than 360 degrees leaves too little known free space around
       the start for a straight edge, every sample fails, and the planner quits after one view.

    Only ``M``, the pose and the :class:`~hqcnbv.planners.base.PlanningContext` are used, never
    the ground truth.
    """

    name = "rhnbv"
    Options = RhnbvOptions

    def __init__(self, options: RhnbvOptions | None = None):
        self.options = options or RhnbvOptions()
        self._rng = np.random.default_rng(0)
        self._context: PlanningContext | None = None
        self.tree: RrtTree | None = None
        self.memory: list[Pose] = []
        self.history: list[Pose] = []
        self._turns = 0
        self._turns_left = 0

    def reset(self, context: PlanningContext, rng: np.random.Generator) -> None:
        self._context = context
        self._rng = np.random.default_rng(rng)
        self.tree = None
        self.memory = []
        self.history = []
        turns = self.options.initial_turns
        if turns is None:
            turns = max(0, math.ceil(2.0 * math.pi / context.camera.fov - 1e-9) - 1)
        self._turns = int(turns)
        self._turns_left = int(turns)

    # -- tree growth ---------------------------------------------------------------------
    def _extend(self, tree: RrtTree, m: NDArray[np.int8],
                masks: tuple[NDArray[np.bool_], NDArray[np.bool_]],
                motion: MotionModel, context: PlanningContext, tx: float, ty: float,
                theta: float | None) -> bool:
        """One extension towards ``(tx, ty)``; ``theta`` None draws a random yaw; ``masks`` are
        ``(m == OCCUPIED, m == UNKNOWN)``."""
        o = self.options
        parent = tree.nearest(tx, ty)
        ox, oy = tree.position(parent)
        dx, dy = tx - ox, ty - oy
        norm = math.hypot(dx, dy)
        if norm <= 1e-12:
            return False
        if norm > o.extension_range:
            dx, dy = dx * o.extension_range / norm, dy * o.extension_range / norm
            norm = o.extension_range
        nx, ny = ox + dx, oy + dy
        end = (nx, ny)
        if o.overshoot > 0.0:
            end = (nx + dx / norm * o.overshoot, ny + dy / norm * o.overshoot)
        if not motion.segment_is_valid(m, (ox, oy), end):
            return False
        if end != (nx, ny) and not motion.segment_is_valid(m, (ox, oy), (nx, ny)):
            return False
        if theta is None:
            theta = float(self._rng.uniform(-math.pi, math.pi))
        g = view_gain(m, Pose(nx, ny, theta), context.camera, context.resolution,
                      blocking=masks[0], unknown=masks[1])
        tree.add(nx, ny, theta, parent, float(g))
        return True

    def plan(self, obs: Observation) -> Proposal:
        o = self.options
        if self._turns_left > 0:
            self._turns_left -= 1
            p = obs.pose
            turn = 2.0 * math.pi / (self._turns + 1)
            return Proposal(Pose(p.x, p.y, wrap_angle(p.theta + turn)),
                            diagnostics={"reason": "initialization"})
        context = obs.context
        motion = context.motion
        m = obs.map
        masks = (m == OCCUPIED, m == UNKNOWN)  # precomputed for every gain
        rng = self._rng
        tree = RrtTree(obs.pose, zero_gain=o.zero_gain, lam=o.degressive_coeff)
        self.tree = tree
        counter = 0
        reinserted = 0
        if o.reinsert_branch:
            for p in self.memory:
                if self._extend(tree, m, masks, motion, context, p.x, p.y, p.theta):
                    counter += 1
                    reinserted += 1
        rad = motion.radius
        lo_x, hi_x = rad, context.width - rad
        lo_y, hi_y = rad, context.height - rad
        loop_count = 0
        while not tree.gain_found or counter < o.initial_iterations:
            if counter > o.cutoff_iterations:
                log.info("rhnbv: no gain found in %d nodes; exploration done", counter)
                return Proposal(obs.pose, done=True, diagnostics={
                    "reason": "no_gain", "tree_size": counter, "iterations": loop_count,
                    "reinserted": reinserted, "best_gain": tree.best_value})
            if loop_count > o.failure_factor * (counter + 1):
                return self._back_to_previous(obs, tree, counter, loop_count, reinserted)
            tx = float(rng.uniform(lo_x, hi_x)) if hi_x > lo_x else 0.5 * context.width
            ty = float(rng.uniform(lo_y, hi_y)) if hi_y > lo_y else 0.5 * context.height
            if self._extend(tree, m, masks, motion, context, tx, ty, None):
                counter += 1
            loop_count += 1
        best = tree.best
        branch = tree.branch(best)
        first = branch[0]
        self.memory = [tree.pose(i) for i in branch[1:]]
        self.history.append(obs.pose)
        target = tree.pose(first)
        return Proposal(target, diagnostics={
            "tree_size": counter,
            "iterations": loop_count,
            "reinserted": reinserted,
            "best_gain": tree.best_value,
            "best_node_gain": tree.node_gain[best],
            "first_node_gain": tree.node_gain[first],
            "branch_length": tree.distance[best],
            "branch_depth": len(branch),
            "edge_length": tree.distance[first],
        })

    def _back_to_previous(self, obs: Observation, tree: RrtTree, counter: int,
                          loop_count: int, reinserted: int) -> Proposal:
        diag = {"tree_size": counter, "iterations": loop_count, "reinserted": reinserted,
                "best_gain": tree.best_value}
        if not self.history:
            log.info("rhnbv: sampling failed with no previous viewpoint; exploration done")
            return Proposal(obs.pose, done=True, diagnostics={"reason": "sampling_failed",
                                                              **diag})
        prev = self.history.pop()
        theta = wrap_angle(prev.theta)
        return Proposal(Pose(prev.x, prev.y, theta),
                        diagnostics={"reason": "back_to_previous", **diag})
