"""The environment's encodings: the map as ``uint8`` codes, and actions as normalised poses, both
plain NumPy and exact where they can be (:func:`decode_map` inverts :func:`encode_map` cell for
cell, and :func:`observed_pose` keeps every heading in ``[-pi, pi]`` unchanged), so a planner
fed the decoded observation sees what the loop holds.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.validation import check_vector
from hqcnbv.world.grid import FREE, OCCUPIED, UNKNOWN
from hqcnbv.world.pose import Pose, wrap_angle

__all__ = [
    "UNKNOWN_CODE",
    "FREE_CODE",
    "OCCUPIED_CODE",
    "N_CODES",
    "encode_map",
    "decode_map",
    "action_to_pose",
    "pose_to_action",
    "observed_pose",
]

UNKNOWN_CODE = 0
"""Observation code of an unknown cell (``M = -1``)."""
FREE_CODE = 1
"""Observation code of a free cell (``M = 0``)."""
OCCUPIED_CODE = 2
"""Observation code of an occupied cell (``M = 100``)."""
N_CODES = 3

# Lookup table from the map's int8 values (offset by 128) to codes; 255 marks values that
# are not map values.
_INVALID = 255
_ENCODE = np.full(256, _INVALID, dtype=np.uint8)
_ENCODE[UNKNOWN + 128] = UNKNOWN_CODE
_ENCODE[FREE + 128] = FREE_CODE
_ENCODE[OCCUPIED + 128] = OCCUPIED_CODE
_DECODE = np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8)


def encode_map(m: NDArray[np.int8]) -> NDArray[np.uint8]:
    """The robot's map as observation codes (a new array).

    Parameters
    ----------
    m : ndarray of int8, shape (n_rows, n_cols)
        The robot's map (-1 unknown, 0 free, 100 occupied).

    Returns
    -------
    ndarray of uint8, shape (n_rows, n_cols)
        0 unknown, 1 free, 2 occupied.

    Raises
    ------
    ConfigError
        ``m`` holds a value other than -1, 0 or 100.

    Notes
    -----
    Map codes (:data:`UNKNOWN_CODE`, :data:`FREE_CODE`, :data:`OCCUPIED_CODE`):

    ========  ===========  ===============================
    code      robot's map  meaning
    ========  ===========  ===============================
    0         -1           unknown (not yet observed)
    1         0            free
    2         100          occupied
    ========  ===========  ===============================

    The map keeps the package's grid convention: ``[row, col]``, row 0 at the **bottom**
    (``y = 0``), so ``map[::-1]`` is the map as an image with north up.

    Examples
    --------
    >>> encode_map(np.array([[-1, 0, 100]], dtype=np.int8)).tolist()
    [[0, 1, 2]]
    """
    codes = _ENCODE[np.asarray(m, dtype=np.int8).astype(np.int16) + 128]
    if codes.size and int(codes.max()) == _INVALID:
        bad = int(np.asarray(m).flat[int(np.argmax(codes == _INVALID))])
        raise ConfigError(f"map value {bad} is not -1, 0 or 100", field="map")
    return codes


def decode_map(codes: NDArray[Any]) -> NDArray[np.int8]:
    """Observation codes back to the robot's map (the inverse of :func:`encode_map`).

    Raises
    ------
    ConfigError
        A code is not 0, 1 or 2.

    Examples
    --------
    >>> decode_map(np.array([[0, 1, 2]], dtype=np.uint8)).tolist()
    [[-1, 0, 100]]
    """
    c = np.asarray(codes)
    if c.size and (int(c.min()) < 0 or int(c.max()) >= N_CODES):
        raise ConfigError(f"map codes must be 0, 1 or 2, got values in [{int(c.min())}, "
                          f"{int(c.max())}]", field="map")
    return _DECODE[c.astype(np.intp)]


def action_to_pose(action: Any, width: float, height: float) -> Pose:
    """The target pose of a normalised action.

    Parameters
    ----------
    action : array_like, shape (3,)
        ``(x, y, theta)`` normalised to ``[-1, 1]``; clipped into it.
    width, height : float
        The area [units].

    Raises
    ------
    ConfigError
        ``action`` is not three finite real numbers (a list, tuple or array of them).

    Notes
    -----
    An action ``a`` in ``[-1, 1]^3`` is the target pose

    ``x = (a[0] + 1) / 2 * W``, ``y = (a[1] + 1) / 2 * H``, ``theta = wrap(pi * a[2])``

    with ``W x H`` the area [units] and ``wrap`` into ``[-pi, pi)``; components outside
    ``[-1, 1]`` are clipped first. :func:`pose_to_action` is its inverse (up to ``float32``
    rounding of the action).

    Examples
    --------
    >>> action_to_pose([-1.0, 1.0, 0.5], 20.0, 10.0)
    Pose(x=0.0, y=10.0, theta=1.5707963267948966)
    """
    # checked, not converted: numpy would parse "1" strings and drop imaginary parts
    a = np.clip(np.asarray(check_vector(action, "action", 3), dtype=np.float64), -1.0, 1.0)
    return Pose(float((a[0] + 1.0) / 2.0 * width), float((a[1] + 1.0) / 2.0 * height),
                wrap_angle(float(a[2]) * math.pi))


def pose_to_action(pose: Pose, width: float, height: float) -> NDArray[np.float32]:
    """The normalised action whose target is ``pose`` (inverse of :func:`action_to_pose`).

    Examples
    --------
    >>> pose_to_action(Pose(5.0, 10.0, -math.pi), 20.0, 10.0).tolist()
    [-0.5, 1.0, -1.0]
    """
    x, y, theta = pose
    a = (2.0 * x / width - 1.0, 2.0 * y / height - 1.0, wrap_angle(theta) / math.pi)
    return np.clip(np.array(a, dtype=np.float32), -1.0, 1.0)


def observed_pose(pose: Pose) -> NDArray[np.float64]:
    """The pose as observed: ``[x, y, theta]`` with the heading wrapped into ``[-pi, pi]``.

    A heading already in ``[-pi, pi]`` is kept as it is (``pi`` stays ``pi``), so that the
    observation carries the loop's pose exactly for every planner's headings.
    """
    theta = pose.theta if -math.pi <= pose.theta <= math.pi else wrap_angle(pose.theta)
    return np.array([pose.x, pose.y, theta], dtype=np.float64)
