"""Map features: every coefficient of the HQC-NBV Hamiltonian from the map ``M`` and the pose.

The paper (section 4.2.1) names the quantities its Hamiltonian is built from -- the unexplored
density ``e_E, e_N, e_W, e_S`` in each cardinal direction and ``e_NE, e_NW, e_SW, e_SE`` along
the diagonals, the observed obstacle proximity ``d_obs / d_max``, the coverage ``c``, the
normalised point density ``rho``, the angular dispersion ``D`` and the target angle with its
bits ``b_i`` -- but does not define them. This module defines each one precisely, computes them
from the robot's map and pose only (never the ground truth), and records every choice as an
option of :class:`FeatureOptions` (see ``docs/paper-mapping.md``). :func:`compute_features`
runs the steps (:mod:`.compute`); each ``e_mode`` is one function of :data:`E_MODES`
(:mod:`.modes`).

Definitions (defaults)
----------------------
*Counted unknown cells* ``U``: the unknown cells of ``M`` whose centre lies within the feature
radius ``R`` of the robot (``R`` = the camera range unless set) and that are visible from the
robot's position with a 360-degree view, known-occupied cells blocking the rays and unknown
cells not blocking (the optimistic gain model of :mod:`hqcnbv.planners.gain`). Unknown cells
behind known walls therefore do not count. If ``U`` is empty the radius doubles (up to the
area diagonal) until it is not (``adaptive_radius``), so the features always point at the
nearest unexplored space there is.

*Sectors*: the four cardinal sectors are 90 degrees wide and centred on the axes (E covers
bearings ``[-45, 45)`` degrees, N ``[45, 135)``, W ``[135, 225)``, S ``[225, 315)``); the four
diagonal sectors are 90 degrees wide and centred on the diagonals (NE covers ``[0, 90)``, NW
``[90, 180)``, SW ``[180, 270)``, SE ``[270, 360)``). Every cell lies in exactly one cardinal and
one diagonal sector; bearings are measured from the robot's position to the cell centre.

``e_k`` (default ``e_mode="reachable"``): the best camera view gain, over the table headings,
at the position the robot would actually reach by moving ``probe_step`` (default: the longest
decode step) along sector ``k``'s centre direction under the loop's own motion rules on ``M``
(:func:`~hqcnbv.planners.hqc.moves.reachable_point`, backed off by ``margin`` when cut short),
each visible unknown cell weighted by ``exp(-max(depth - res, 0) / unknown_decay)``
(``depth``: its distance to the nearest known-free cell), over the cell count of a full camera
wedge. If no probe position sees anything unknown, ``e_k`` is the decrease of the geodesic
distance to the nearest frontier per probe step instead, through the cells where the loop lets
the robot stand (:func:`frontier_distance`, on the rules of :mod:`hqcnbv.planners.geometry`).
The cardinal and the diagonal four are then divided by their maximum (``relative``).

``e_k`` (``e_mode="candidates"``, the map-ranked decoding's): the same gain at the best of the
decodable moves (:func:`~hqcnbv.planners.hqc.moves.candidate_moves`) of cardinal direction
``k``, or, for a diagonal sector, of the moves whose bearing lies in it; every move's position
and gain is recorded (``Features.candidates``).

``e_k`` (``e_mode="density"``, the paper's words): (number of counted unknown cells in sector
``k``) / (number of cells a full quarter-disc of radius ``R`` holds, ``pi R^2 / 4 / res^2``),
in ``[0, 1]`` (``normalise="sector_area"``; ``"in_area"`` divides by the sector's cells inside
the area instead, a true density).

``d_obs`` = distance [units] from the robot to the nearest known-occupied cell centre or to the
area border, whichever is nearer; ``d_max`` = the camera range unless set; the Hamiltonian uses
``min(d_obs / d_max, 1)``.

``c`` = known cells of ``M`` over all cells (:func:`hqcnbv.world.grid.known_fraction`), the
coverage estimate the robot can compute (``coverage="known_free"`` gives known-free cells over
all cells not known to be occupied instead).

``rho`` = counted unknown cells over all cells of the disc of radius ``R`` inside the area:
the normalised density of unexplored points around the robot, in ``[0, 1]``.

``D`` = ``1 - |mean of the unit vectors from the robot to the counted unknown cells|``, in
``[0, 1]``: 0 when all unexplored space lies in one bearing, 1 when it surrounds the robot
evenly (0 by convention when ``U`` is empty).

Target angle (default ``target="best_gain"``): the table heading of the largest view gain at
the probe position of the best cardinal sector (``e_mode="reachable"``) or at the pose
(``"density"``); ``"mean_bearing"`` is the circular mean bearing of the unit vectors to ``U``,
``"centroid"`` the bearing of the centroid of ``U``. Its bits ``b_i = 2 * bit_i - 1`` in
``{-1, +1}`` come from the orientation bits of the nearest table heading
(:func:`hqcnbv.planners.hqc.decode_tables.heading_bits`); with this sign, the Z terms
``alpha_i Z_i`` with ``alpha_i`` proportional to ``b_i`` are minimised exactly by the
target heading's bits (bit 1 <-> ``Z = -1``).

``frontier`` (the planner is done without one): whether the map has a frontier cell, a
known-free cell with an unknown 4-neighbour (:func:`hqcnbv.planners.geometry.has_frontier`,
the rule every planner uses).
"""

from __future__ import annotations

from hqcnbv.planners.hqc.features.compute import compute_features
from hqcnbv.planners.hqc.features.maps import frontier_distance, geodesic_to_frontier
from hqcnbv.planners.hqc.features.modes import E_MODES, Scan, SectorScores
from hqcnbv.planners.hqc.features.records import FeatureOptions, Features
from hqcnbv.planners.hqc.features.sectors import CARDINALS, DIAGONALS, SECTOR_ANGLES, sector_masks

__all__ = [
    "FeatureOptions",
    "Features",
    "compute_features",
    "E_MODES",
    "Scan",
    "SectorScores",
    "sector_masks",
    "geodesic_to_frontier",
    "frontier_distance",
    "CARDINALS",
    "DIAGONALS",
    "SECTOR_ANGLES",
]
