"""Names that moved out of ``hqcnbv.quantum`` stay importable from their old places for one
release, with a DeprecationWarning, and are the very objects of their new homes."""

from __future__ import annotations

import importlib

import pytest

import hqcnbv.planners.hqc as hqc
from hqcnbv.planners import geometry
from hqcnbv.planners.hqc import decoding, features, hamiltonian, moves, tables
from hqcnbv.planners.hqc.features import maps
from hqcnbv.quantum import exact

MOVED = [
    ("hqcnbv.quantum", "compute_features", features),
    ("hqcnbv.quantum", "Features", features),
    ("hqcnbv.quantum", "FeatureOptions", features),
    ("hqcnbv.quantum", "build_hamiltonian", hamiltonian),
    ("hqcnbv.quantum", "hamiltonian_components", hamiltonian),
    ("hqcnbv.quantum", "HamiltonianWeights", hamiltonian),
    ("hqcnbv.quantum", "HamiltonianStructure", hamiltonian),
    ("hqcnbv.quantum", "DecodeTables", tables),
    ("hqcnbv.quantum", "DIRECTIONS", tables),
    ("hqcnbv.quantum", "heading_bits", tables),
    ("hqcnbv.quantum", "decode", decoding),
    ("hqcnbv.quantum", "Decoded", decoding),
    ("hqcnbv.quantum.features", "compute_features", features),
    ("hqcnbv.quantum.features", "sector_masks", features),
    ("hqcnbv.quantum.features", "has_frontier", geometry),
    ("hqcnbv.quantum.features", "standable", maps),
    ("hqcnbv.quantum.features", "geodesic_to_frontier", features),
    ("hqcnbv.quantum.features", "reachable_point", moves),
    ("hqcnbv.quantum.hamiltonian", "build_hamiltonian", hamiltonian),
    ("hqcnbv.quantum.hamiltonian", "pauli_terms", hamiltonian),
    ("hqcnbv.quantum.hamiltonian", "VARIANTS", hamiltonian),
    ("hqcnbv.quantum.encoding", "DecodeTables", tables),
    ("hqcnbv.quantum.encoding", "DIRECTION_ANGLES", tables),
    ("hqcnbv.quantum.encoding", "heading_index", tables),
    ("hqcnbv.quantum.encoding", "decode", decoding),
    ("hqcnbv.quantum.optimizers", "exact_ground_state", exact),
    ("hqcnbv.quantum.optimizers", "ExactSolver", exact),
    ("hqcnbv.quantum.optimizers", "ground_energy", exact),
    ("hqcnbv.quantum.optimizers.exact", "ground_space_probabilities", exact),
    ("hqcnbv.quantum.optimizers.exact", "lowest_eigenpairs", exact),
]


@pytest.mark.parametrize(("old", "name", "new"), MOVED, ids=lambda v: getattr(v, "__name__", v))
def test_moved_name_warns_and_is_the_new_object(old: str, name: str, new: object) -> None:
    module = importlib.import_module(old)
    with pytest.warns(DeprecationWarning, match=f"{name} moved to {new.__name__}"):  # type: ignore[attr-defined]
        got = getattr(module, name)
    assert got is getattr(new, name)


def test_from_import_of_a_moved_name_warns() -> None:
    with pytest.warns(DeprecationWarning, match="removed in 0.3"):
        from hqcnbv.quantum.features import compute_features
    assert compute_features is hqc.compute_features


@pytest.mark.parametrize("old", ["hqcnbv.quantum", "hqcnbv.quantum.features",
                                 "hqcnbv.quantum.encoding", "hqcnbv.quantum.optimizers"])
def test_unknown_names_still_raise_attribute_error(old: str) -> None:
    with pytest.raises(AttributeError, match="no_such_name"):
        _ = importlib.import_module(old).no_such_name


def test_deprecated_standable_is_the_loop_standing_rule() -> None:
    import numpy as np

    from hqcnbv.motion import MotionModel
    from hqcnbv.world.grid import FREE, UNKNOWN

    m = np.full((8, 8), FREE, dtype=np.int8)
    m[4, 5] = UNKNOWN
    with pytest.warns(DeprecationWarning, match="traversable_mask"):
        st = maps.standable(m, 0.25, 0.25)
    want = geometry.traversable_mask(m, MotionModel(2.0, 2.0, 0.25, clearance=0.25))
    assert np.array_equal(st, want) and not st[4, 4] and st[2, 2]


def test_registry_entry_resolves_to_the_package() -> None:
    from hqcnbv.planners import planner_class

    assert planner_class("hqc") is hqc.HQCPlanner
