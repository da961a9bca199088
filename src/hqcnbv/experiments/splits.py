"""Tuning apart from evaluation: disjoint generator seed ranges, the tuning scene set, and the
check every tuning configuration passes before anything runs.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError, HqcnbvError
from hqcnbv.experiments.scenes import GEN_PREFIX, MAP_PREFIX, generated_ref, parse_generated
from hqcnbv.world.generate import KINDS
from hqcnbv.world.scene import builtin_scenes, load_scene

__all__ = [
    "TUNING_SEEDS",
    "HELD_OUT_SEEDS",
    "SEED_SPLITS",
    "PAPER_SCENES",
    "TUNING_SCENE_HASHES",
    "tuning_scene_dir",
    "tuning_scene_refs",
    "is_tuning_scene_file",
    "check_scene_ref",
    "check_tuning_config",
]

#: Generator seeds for tuning (every kind).
TUNING_SEEDS = range(0, 10_000)
#: Generator seeds held out for evaluation (every kind).
HELD_OUT_SEEDS = range(1_000_000, 2**63 - 1)
#: kind -> (tuning seeds, held-out seeds).
SEED_SPLITS: Mapping[str, tuple[range, range]] = {
    kind: (TUNING_SEEDS, HELD_OUT_SEEDS) for kind in KINDS}
#: The paper's scenes: evaluation only.
PAPER_SCENES: tuple[str, ...] = ("S1", "S2", "S3", "S4")
#: The tuning scenes by name: geometry hash of ``benchmarks/tuning_scenes/<name>.yaml``.
TUNING_SCENE_HASHES: Mapping[str, str] = {
    "T1": "0425ff1aa7e3c0fc",
    "T2": "c820c8015e0f763d",
    "T3": "f83451f8183e1cf1",
}

_PAPER = re.compile(r"^s[1-4]$", re.IGNORECASE)


def tuning_scene_dir() -> Path:
    """``benchmarks/tuning_scenes`` of the source checkout the package runs from, else under
    the working directory."""
    here = Path(__file__).resolve().parents[3] / "benchmarks" / "tuning_scenes"
    return here if here.is_dir() else Path.cwd() / "benchmarks" / "tuning_scenes"


def tuning_scene_refs(generated_per_kind: int = 3, *,
                      size: tuple[float, float] | None = None) -> tuple[str, ...]:
    """The tuning scene set: the files T1-T3, then ``generated_per_kind`` generated scenes
    of each kind from the start of the tuning range (as scene references)."""
    files = tuple(str(tuning_scene_dir() / f"{name}.yaml") for name in TUNING_SCENE_HASHES)
    gen = tuple(generated_ref(kind, TUNING_SEEDS[i], size) for kind in KINDS
                for i in range(generated_per_kind))
    return files + gen


def _paper_hashes() -> dict[str, str]:
    return {load_scene(n).geometry_hash: n for n in builtin_scenes() if _PAPER.match(n)}


def is_tuning_scene_file(path: str | Path) -> bool:
    """Whether the file is one of T1-T3 (by its geometry, :data:`TUNING_SCENE_HASHES`)."""
    try:
        scene = load_scene(path)
    except HqcnbvError:
        return False
    return scene.raster is None and scene.geometry_hash in TUNING_SCENE_HASHES.values()


def _refuse(why: str, source: str | None, field: str) -> ConfigError:
    return ConfigError(f"{why} (tune only on T1-T3 and generated scenes with seeds in "
                       f"{TUNING_SEEDS.start}..{TUNING_SEEDS.stop - 1}; S1-S4, the real maps "
                       f"and seeds from {HELD_OUT_SEEDS.start} on are for evaluation)",
                       source=source, field=field)


def _file_verdict(path: Path) -> str | None:
    """Why the file is evaluation-only, or ``None``."""
    if _PAPER.match(path.stem):
        return f"names the paper scene {path.stem.upper()}"
    if not path.is_file():
        return None
    try:
        scene = load_scene(path)
    except HqcnbvError:
        return None
    if scene.raster is not None:
        return f"{path} is a real map (held out)"
    paper = _paper_hashes().get(scene.geometry_hash)
    if paper is not None:
        return f"{path} has the geometry of the paper scene {paper}"
    return None


def check_scene_ref(ref: str, *, source: str | None = None, field: str = "scene",
                    base: Path | None = None, tuning_only: bool = True) -> None:
    """Raise unless ``ref`` may be tuned on.

    Parameters
    ----------
    ref : str
        A scene reference (:mod:`hqcnbv.experiments.scenes`).
    source, field : str
        What an error names.
    base : Path, optional
        Folder relative file references are read from (a configuration's folder).
    tuning_only : bool
        Also refuse anything that is not a tuning scene (a ``scenes`` entry); otherwise
        refuse only what is evaluation-only (any other string of a configuration).
    """
    text = ref.strip()
    if _PAPER.match(text):
        raise _refuse(f"names the paper scene {text.upper()}", source, field)
    if text.startswith(MAP_PREFIX):
        raise _refuse(f"names the real map {text[len(MAP_PREFIX):]!r} (held out)", source,
                      field)
    if text.startswith(GEN_PREFIX):
        kind, seed, _ = parse_generated(text)
        if kind not in KINDS:
            raise ConfigError(f"unknown kind {kind!r} (one of {', '.join(KINDS)})",
                              source=source, field=field)
        if seed in HELD_OUT_SEEDS:
            raise _refuse(f"names the held-out seed {seed}", source, field)
        if seed not in TUNING_SEEDS:
            raise _refuse(f"seed {seed} is outside the tuning range", source, field)
        return
    looks_like_file = text.lower().endswith((".yaml", ".yml", ".pgm", ".png"))
    if not (looks_like_file or tuning_only):
        return
    path = Path(text)
    if base is not None and not path.is_absolute():
        path = base / path
    why = _file_verdict(path)
    if why is not None:
        raise _refuse(why, source, field)
    if tuning_only and not is_tuning_scene_file(path):
        raise _refuse(f"{text!r} is not a tuning scene (not T1-T3 by its geometry, nor a "
                      f"gen: reference)", source, field)


def _walk(value: Any, path: str) -> Iterator[tuple[str, Any]]:
    yield path, value
    if isinstance(value, Mapping):
        for k, v in value.items():
            yield from _walk(v, f"{path}.{k}" if path else str(k))
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            yield from _walk(v, f"{path}[{i}]")


def check_tuning_config(config: Mapping[str, Any], *, source: str | None = None,
                        base: Path | None = None) -> None:
    """Raise :class:`ConfigError` if a tuning configuration names anything evaluation-only.

    Parameters
    ----------
    config : Mapping
        The configuration as read from YAML. Every entry of its ``scenes`` list must be a
        tuning scene; anywhere else, no string may name S1-S4, a real map or a held-out
        generated scene, and no integer may lie in :data:`HELD_OUT_SEEDS`.
    source : str, optional
        The file to name in errors.
    base : Path, optional
        Folder relative file references are read from (default: the folder of ``source``).

    Raises
    ------
    ConfigError
        Naming the field at fault.

    Notes
    -----
    - *Seeds.* Generated scenes (:func:`hqcnbv.world.generate.generate_scene`) are drawn from
      :data:`TUNING_SEEDS` (0 to 9,999) for tuning and from :data:`HELD_OUT_SEEDS` (1,000,000 on)
      for evaluation, for every kind alike (:data:`SEED_SPLITS`); nothing in between is used.
    - *Tuning scenes.* ``benchmarks/tuning_scenes/T1-T3.yaml`` (known by their geometry hashes,
      :data:`TUNING_SCENE_HASHES`, so a copy elsewhere is still recognised and an edited file is
      not) and generated scenes from the tuning range.
    - *Evaluation only.* The paper's scenes S1-S4 (by name, by a file named after them, or by
      their geometry), the shipped real maps (``map:`` references, ROS map files) and generated
      scenes from the held-out range.

    :func:`check_tuning_config` refuses a configuration that names anything evaluation-only
    anywhere, any integer in the held-out range anywhere, or a ``scenes`` entry that is not a
    tuning scene. Scene references are those of :mod:`hqcnbv.experiments.scenes` (``gen:KIND:SEED``,
    ``gen:KIND:SEED:WxH``, ``map:NAME``, a built-in name, a file).
    """
    if not isinstance(config, Mapping):
        raise ConfigError("a tuning configuration must be a mapping", source=source)
    if base is None and source is not None:
        base = Path(source).parent
    scenes = config.get("scenes")
    if scenes is not None and not isinstance(scenes, list):
        raise ConfigError("expected a list of scene references", source=source, field="scenes")
    for i, ref in enumerate(scenes or []):
        if not isinstance(ref, str):
            raise ConfigError(f"expected a scene reference, got {ref!r}", source=source,
                              field=f"scenes[{i}]")
        check_scene_ref(ref, source=source, field=f"scenes[{i}]", base=base)
    for field, value in _walk(config, ""):
        if isinstance(value, bool):
            continue
        if isinstance(value, int) and value in HELD_OUT_SEEDS:
            raise _refuse(f"names the held-out seed {value}", source, field)
        if isinstance(value, str) and not field.startswith("scenes["):
            check_scene_ref(value, source=source, field=field, base=base, tuning_only=False)
