"""The foundation layer: options, validation, I/O and registries; it imports nothing of the
package but :mod:`hqcnbv.errors`.
"""

from __future__ import annotations

from hqcnbv.foundation.io import (
    TIMING_FIELDS,
    atomic_path,
    default_file_mode,
    jsonable,
    strip_timing,
    write_json_atomic,
    write_text_atomic,
)
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits
from hqcnbv.foundation.options import OptionsMixin
from hqcnbv.foundation.registry import Registry
from hqcnbv.foundation.validation import (
    check_bool,
    check_choice,
    check_int,
    check_positive,
    check_real,
)
from hqcnbv.foundation.yamlio import load_yaml_file, load_yaml_text

__all__ = [
    "DEFAULT_LIMITS",
    "Limits",
    "OptionsMixin",
    "Registry",
    "TIMING_FIELDS",
    "atomic_path",
    "check_bool",
    "check_choice",
    "check_int",
    "check_positive",
    "check_real",
    "default_file_mode",
    "jsonable",
    "load_yaml_file",
    "load_yaml_text",
    "strip_timing",
    "write_json_atomic",
    "write_text_atomic",
]
