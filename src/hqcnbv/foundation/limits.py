"""Resource limits: the largest inputs the package accepts before it allocates anything.

Every limit is checked up front and a breach is one :class:`~hqcnbv.errors.ConfigError`
(or :class:`~hqcnbv.errors.SceneError` / :class:`~hqcnbv.errors.MapError`) naming the file or
option, the size asked for and the limit. The defaults fit a machine of about 24 GB with a
few worker processes; a user with a big map raises the one that stops it, knowingly:

>>> from hqcnbv.foundation.limits import Limits
>>> Limits(max_cells=100_000_000).max_cells
100000000

Functions that check a limit take ``limits=None`` (meaning ``Limits()``).
"""

from __future__ import annotations

from dataclasses import dataclass

from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.validation import check_int, check_positive

__all__ = ["Limits", "DEFAULT_LIMITS"]


@dataclass(frozen=True)
class Limits(OptionsMixin):
    """Resource limits, with defaults for a machine of about 24 GB.

    Parameters
    ----------
    max_cells : int
        Grid cells (``rows x cols``) of a scene or a resampled ROS map. A run's peak memory
        grows by about 60 bytes per cell (measured with the frontier and greedy planners on
        1,000 x 1,000 cells; random, rhnbv and hqc need less per cell), so the default of
        25 M cells (e.g. 5,000 x 5,000) is about 1.5 GB per process.
    max_image_pixels : int
        Pixels (``width x height``) of a ROS map image, checked from the image header before
        any pixel is decoded. Decoding holds about 30 (PGM) to 60 (colour through Pillow)
        bytes per pixel, so the default of 64 M pixels (8,000 x 8,000) is 2 to 4 GB. Pillow
        itself refuses images above twice ``PIL.Image.MAX_IMAGE_PIXELS`` (179 M pixels by
        default); raise that too to go beyond it.
    max_file_bytes : int
        Size of a YAML file (scene, map or options) or YAML text [bytes], checked before
        parsing. The pure-Python parser takes about 5 s and 150 MB per MB (measured on a
        scene of one 60,000-point polygon); a scene file is a few KB. Default 1 MB.
    max_yaml_aliases : int
        YAML aliases (``*name``) allowed in one document. Default 0: scene, map and option
        files need none, and aliases are how a small file expands into gigabytes ("billion
        laughs"). When raised, a document whose alias-expanded node count exceeds
        ``max_file_bytes`` (the most an alias-free file of that size can hold) is refused
        too.
    max_yaml_depth : int
        Nesting depth of YAML nodes. Default 64 (a scene needs 6, its numbers counted);
        beyond about 300 the parser would exhaust Python's recursion limit.
    max_range : float
        Camera range [units]. Default 1e6: no scene needs more, and a range near the
        largest float overflows the sensor's cell arithmetic.
    max_clearance_cells : float
        Robot clearance radius in cells (``clearance / resolution``). Every motion check
        allocates the clearance disk's bounding square, so the default of 1,000 cells is a
        2,001 x 2,001 square (about 200 MB of work arrays per check).
    """

    max_cells: int = 25_000_000
    max_image_pixels: int = 64_000_000
    max_file_bytes: int = 1_000_000
    max_yaml_aliases: int = 0
    max_yaml_depth: int = 64
    max_range: float = 1e6
    max_clearance_cells: float = 1000.0

    def __post_init__(self) -> None:
        check_int(self.max_cells, "max_cells", minimum=1)
        check_int(self.max_image_pixels, "max_image_pixels", minimum=1)
        check_int(self.max_file_bytes, "max_file_bytes", minimum=1)
        check_int(self.max_yaml_aliases, "max_yaml_aliases", minimum=0)
        check_int(self.max_yaml_depth, "max_yaml_depth", minimum=1)
        check_positive(self.max_range, "max_range")
        check_positive(self.max_clearance_cells, "max_clearance_cells")


DEFAULT_LIMITS = Limits()
"""The limits used when a function is given ``limits=None``."""
