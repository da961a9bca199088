"""The experiment table as data: :data:`EXPERIMENTS` (listed in :func:`default_experiments`) is
the one place where experiment ids, arm labels, scenes and budgets are written.
Longer than 400 lines: the table is one declarative value, every experiment written beside the
arms it shares with the others; split across modules it could no longer be read in one place.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.validation import check_choice, check_int, check_real

__all__ = [
    "Arm", "Experiment", "KINDS", "BOUND_PLANNER", "HQC_NBV", "RH_NBV", "FRONTIER", "GREEDY",
    "TOUR", "HQC_EXACT", "ORACLE", "CLASSICAL", "CONTROL_ARMS", "OURS_ARMS", "HELD_OUT",
    "OBJECTIVE_ID", "OBJECTIVE_ARMS", "OBJ_MEAN", "OBJ_CVAR", "OBJ_EXACT", "OBJ_RANDOM", "NOISE",
    "NOISE_DEVICES", "NOISE_ARMS", "HELD_OUT_KINDS", "HELD_OUT_PER_KIND",
    "HELD_OUT_SEEDS_PER_SCENE", "PAPER_SEEDS", "OBJECTIVE_SEEDS", "LOOKAHEAD_SEEDS",
    "NOISE_SEEDS", "REAL_MAPS", "heldout_scenes", "heldout_arms", "HELD_OUT_ARMS",
    "HELD_OUT_SKIPPED", "arm_title", "ANSATZE", "HAMILTONIANS", "ENGINES", "EXPERIMENTS",
    "EXPERIMENT_IDS", "FIGURE_NAMES", "default_experiments", "stand_in_experiments", "TEAM_ID",
    "TEAM_ROBOTS", "TEAM_ROBOTS_CLASSICAL", "TEAM_PER_KIND", "TEAM_SEEDS", "TEAM_PLANNERS",
    "TEAM_CLASSICAL", "INDEPENDENT", "INDEPENDENT_TOUR", "COORDINATED", "COORDINATED_GREEDY",
    "JOINT_EXACT",
    "JOINT_ANNEAL", "HQC_TEAM", "HQC_TEAM_EXACT", "team_label", "team_arms"]

#: Experiment kinds: coverage curves, optimiser convergence, sample panels, timing.
KINDS: tuple[str, ...] = ("coverage", "convergence", "samples", "timing", "team")
#: How an experiment's runs start: the paper's fixed start, or a random one per seed.
STARTS: tuple[str, ...] = ("random", "fixed")

#: Pseudo-planner name of the offline oracle bound (not an online planner).
BOUND_PLANNER = "oracle"

#: Arm labels of the planners compared in E4-E6.
HQC_NBV = "HQC-NBV"
RH_NBV = "RH-NBV"
FRONTIER = "Frontier"
GREEDY = "Greedy"
TOUR = "Tour"
HQC_EXACT = "HQC-exact"
ORACLE = "oracle"
#: The paper's classical baselines.
CLASSICAL: tuple[str, ...] = (RH_NBV, FRONTIER)
#: Control arms (drawn dashed): HQC-NBV with the exact ground state instead of the optimiser.
CONTROL_ARMS: tuple[str, ...] = (HQC_EXACT,)
#: Arms of planners that are ours, not the paper's (marked "(ours)" in tables and figures).
OURS_ARMS: tuple[str, ...] = (GREEDY, TOUR)
#: Id of the held-out experiment.
HELD_OUT = "H"
#: Held-out generator kinds, scenes per kind, seeds per scene (the scene is the unit).
HELD_OUT_KINDS: tuple[str, ...] = ("rooms", "maze", "clutter")
HELD_OUT_PER_KIND = 12
HELD_OUT_SEEDS_PER_SCENE = 1
#: Seeds of the paper's experiments E1-E6 (fixed starts: a seed varies only the runs' own
#: randomness, the circuit's initial angles and shots), of the objective (E7) and lookahead
#: (E8) experiments on their fixed scene sets, and of the device-noise experiment (N). The
#: default suite's compute is held to 15 minutes on 2 cores (``SUITE_BUDGET_S``); where seeds
#: had to give, the held-out experiment keeps its 38 scenes (the scene is the unit) and
#: runs one start each.
PAPER_SEEDS = 5
OBJECTIVE_SEEDS = 3
LOOKAHEAD_SEEDS = 3
NOISE_SEEDS = 2
#: The shipped real ROS maps (``tests/data/maps/``) of the held-out experiment.
REAL_MAPS: tuple[str, ...] = ("depot", "tb3_sandbox")
#: Arm labels of the ablations (each is also the option value it sets).
ANSATZE: tuple[str, ...] = ("FA", "NE", "IG", "EG")
HAMILTONIANS: tuple[str, ...] = ("CH", "NC", "SQX")
ENGINES: tuple[str, ...] = ("statevector", "qiskit", "aer")
#: Id of the device-noise experiment (the ``ibm`` engine's fast path on fake IBM devices).
NOISE = "N"
#: Its two fake devices: Heron (fake Torino) and Eagle (fake Sherbrooke).
NOISE_DEVICES: tuple[str, ...] = ("fake_torino", "fake_sherbrooke")


def arm_title(label: str) -> str:
    """An arm's label as tables and legends show it: ours and controls marked."""
    if label in OURS_ARMS:
        return f"{label} (ours)"
    if label in CONTROL_ARMS:
        return f"{label} (control)"
    return label


def _check_label(label: str, what: str) -> None:
    if not label or any(ch.isspace() or ch in ":;," for ch in label):
        raise ConfigError(f"must be non-empty without spaces, ':', ';' or ',', got {label!r}",
                          field=what)


@dataclass(frozen=True)
class Arm:
    """One curve of an experiment: a labelled planner with options.

    Parameters
    ----------
    label : str
        Short label used in figures, tables and claims (e.g. ``"FA"``, ``"RH-NBV"``).
    planner : str
        Registered planner name, or ``"oracle"`` for the offline bound.
    options : Mapping
        Planner options (merged over the suite's per-planner defaults).
    robots : int
        Robots of a team arm (an experiment of kind ``"team"``); 1 for every other arm.
    """

    label: str
    planner: str
    options: Mapping[str, Any] = field(default_factory=dict)
    robots: int = 1

    def __post_init__(self) -> None:
        _check_label(self.label, "arm.label")
        check_int(self.robots, "arm.robots", minimum=1)

    def to_dict(self) -> dict[str, Any]:
        d = {"label": self.label, "planner": self.planner, "options": dict(self.options)}
        return d if self.robots == 1 else {**d, "robots": self.robots}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Arm:
        return cls(str(d["label"]), str(d["planner"]), dict(d.get("options") or {}),
                   int(d.get("robots", 1)))


@dataclass(frozen=True)
class Experiment:
    """One experiment: arms x scenes x seeds.

    Parameters
    ----------
    id : str
        ``"E1"`` ... ``"E8"``, ``"T"`` (timing), ``"H"`` (held-out), ``"N"`` (device noise) or
        any label.
    title : str
        What it shows.
    figure : str
        The paper's figure it reproduces (e.g. ``"Fig. 2"``; ``""`` beyond the paper).
    scenes : tuple of str
        Scene names.
    arms : tuple of Arm
        The compared arms.
    kind : str
        ``"coverage"``, ``"convergence"``, ``"samples"`` or ``"timing"``.
    seeds : int, optional
        Number of seeds (default: the suite's).
    max_views : int, optional
        View budget for every scene (default: the suite's per-scene budget).
    start : {"random", "fixed"}
        ``"random"``: each (scene, seed) starts from its own pose
        (:func:`hqcnbv.loop.starts.random_start`), the same for every arm;
        ``"fixed"``: every run starts from the scene's start pose (the paper's E1-E6).
    coverage_target : float, optional
        The runs' coverage target (default: the suite's).
    """

    id: str
    title: str
    figure: str
    scenes: tuple[str, ...]
    arms: tuple[Arm, ...]
    kind: str = "coverage"
    seeds: int | None = None
    max_views: int | None = None
    start: str = "random"
    coverage_target: float | None = None

    def __post_init__(self) -> None:
        _check_label(self.id, "experiment.id")
        if self.coverage_target is not None:
            check_real(self.coverage_target, f"{self.id}.coverage_target", low=0.0, high=1.0,
                       low_open=True)
        check_choice(self.kind, f"{self.id}.kind", KINDS)
        check_choice(self.start, f"{self.id}.start", STARTS)
        labels = [a.label for a in self.arms]
        if len(set(labels)) != len(labels):
            raise ConfigError(f"duplicate arm labels {labels}", field=f"{self.id}.arms")

    def arm(self, label: str) -> Arm:
        """The arm labelled ``label``."""
        for a in self.arms:
            if a.label == label:
                return a
        raise KeyError(label)

    def to_dict(self) -> dict[str, Any]:
        return {"id": self.id, "title": self.title, "figure": self.figure,
                "scenes": list(self.scenes), "arms": [a.to_dict() for a in self.arms],
                "kind": self.kind, "seeds": self.seeds, "max_views": self.max_views,
                "start": self.start,
                **({} if self.coverage_target is None
                   else {"coverage_target": self.coverage_target})}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Experiment:
        return cls(str(d["id"]), str(d.get("title", "")), str(d.get("figure", "")),
                   tuple(d["scenes"]), tuple(Arm.from_dict(a) for a in d["arms"]),
                   str(d.get("kind", "coverage")), d.get("seeds"), d.get("max_views"),
                   str(d.get("start", "fixed")), d.get("coverage_target"))


def _hqc(ansatz: str = "FA", hamiltonian: str = "CH", **options: Any) -> dict[str, Any]:
    """Options of an ``hqc`` arm: the ansatz and Hamiltonian first, then the rest."""
    return {"ansatz": ansatz, "hamiltonian": hamiltonian, **options}


_MAIN = Arm(HQC_NBV, "hqc", _hqc())
_GREEDY = Arm(GREEDY, "greedy")
_TOUR = Arm(TOUR, "tour")
# No exact (MILP) cover in the sweep: on S1-S4 HiGHS proves nothing within minutes (see the
# oracle's docs); greedy cover (upper) and Lagrangian/counting (lower) bounds are reported.
_ORACLE = Arm(ORACLE, BOUND_PLANNER, {"exact": False})

#: The experiment table (do not mutate: :func:`default_experiments` hands out copies).
EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment("E1", "Entanglement ablation: coverage against views", "Fig. 2", ("S1", "S2"),
               (*(Arm(a, "hqc", _hqc(ansatz=a)) for a in ANSATZE), _GREEDY, _TOUR),
               start="fixed", seeds=PAPER_SEEDS),
    Experiment("E2", "Coherence ablation: coverage against views", "Fig. 3", ("S1", "S2"),
               (*(Arm(h, "hqc", _hqc(hamiltonian=h)) for h in HAMILTONIANS), _GREEDY, _TOUR),
               start="fixed", seeds=PAPER_SEEDS),
    Experiment("E3", "Convergence of one optimisation: normalised gap against iteration",
               "Fig. 4 (left)", ("S1", "S2"),
               tuple(Arm(h, "hqc", _hqc(hamiltonian=h)) for h in HAMILTONIANS),
               kind="convergence", start="fixed", seeds=PAPER_SEEDS),
    Experiment("E4", "Scaling: HQC-NBV coverage against views on S1-S4", "Fig. 4 (right)",
               ("S1", "S2", "S3", "S4"), (_MAIN, _GREEDY, _TOUR, _ORACLE), start="fixed",
               seeds=PAPER_SEEDS),
    Experiment("E5", "Comparison with classical planners", "Figs. 6, 7",
               ("S1", "S2", "S3", "S4"),
               (_MAIN, Arm(RH_NBV, "rhnbv"), Arm(FRONTIER, "frontier"), _GREEDY, _TOUR,
                Arm(HQC_EXACT, "hqc", _hqc(optimizer="exact")), _ORACLE), start="fixed",
               seeds=PAPER_SEEDS),
    Experiment("E6", "Sample views planned by HQC-NBV", "Fig. 5", ("S1", "S2", "S3"),
               (_MAIN,), kind="samples", start="fixed", seeds=PAPER_SEEDS),
    Experiment("T", "Planning time per view by engine", "", ("S1",),
               tuple(Arm(e, "hqc", _hqc(engine=e)) for e in ENGINES),
               kind="timing", seeds=1, max_views=6),
)


def heldout_scenes(per_kind: int = HELD_OUT_PER_KIND, maps: Sequence[str] = REAL_MAPS
                   ) -> tuple[str, ...]:
    """References of the held-out scenes: ``per_kind`` generated scenes of each kind, from
    consecutive seeds of the held-out range (rooms first), then the real maps."""
    from hqcnbv.experiments.scenes import generated_ref, map_ref
    from hqcnbv.experiments.splits import HELD_OUT_SEEDS

    seeds = list(itertools.islice(iter(HELD_OUT_SEEDS), per_kind * len(HELD_OUT_KINDS)))
    refs = [generated_ref(kind, seeds[i * per_kind + j])
            for i, kind in enumerate(HELD_OUT_KINDS) for j in range(per_kind)]
    return (*refs, *(map_ref(m) for m in maps))


def heldout_arms(experiments: Sequence[Experiment]) -> tuple[Arm, ...]:
    """Every online arm of the comparison experiments (E5 and any later coverage experiment
    beyond the paper's ablations), in table order; an arm whose planner and options repeat an
    earlier one is left out."""
    arms: list[Arm] = []
    seen: set[str] = set()
    for e in experiments:
        if e.kind != "coverage" or e.id in ("E1", "E2", "E4", HELD_OUT, NOISE,
                                                     LOOKAHEAD_ID):
            continue
        for a in e.arms:
            key = f"{a.planner}|{sorted(a.options.items())!r}"
            if a.planner == BOUND_PLANNER or key in seen or a.label in {x.label for x in arms}:
                continue
            seen.add(key)
            arms.append(a)
    return tuple(arms)


def _device(backend: str = NOISE_DEVICES[0], obj: bool = False, **engine: Any) -> dict[str, Any]:
    """Options of a device arm: HQC-NBV on the ``ibm`` engine's fast path."""
    opts: dict[str, Any] = {"engine": "ibm", "engine_options": {"backend": backend, **engine}}
    return {"ansatz": "FA", **opts, "formulation": "objective"} if obj else _hqc(**opts)


#: The device-noise arms: ideal (no noise, the same shot estimation), both devices (the first
#: step of each run re-run on the faithful path), Torino x0.5, x2, with readout mitigation; then the
#: objective formulation (mostly the argmin without noise): ideal, both devices, Torino x2.
NOISE_ARMS: tuple[Arm, ...] = (
    Arm("ideal", "hqc", _device(noise_scale=0.0)),
    Arm("Torino", "hqc", _device(faithful_check=1)),
    Arm("Sherbrooke", "hqc", _device(NOISE_DEVICES[1], faithful_check=1)),
    Arm("Torino-x0.5", "hqc", _device(noise_scale=0.5)),
    Arm("Torino-x2", "hqc", _device(noise_scale=2.0)),
    Arm("Torino-RO", "hqc", _device(mitigation="readout")),
    Arm("ideal-obj", "hqc", _device(obj=True, noise_scale=0.0)),
    Arm("Torino-obj", "hqc", _device(obj=True)),
    Arm("Sherbrooke-obj", "hqc", _device(NOISE_DEVICES[1], obj=True)),
    Arm("Torino-x2-obj", "hqc", _device(obj=True, noise_scale=2.0)),
)
EXPERIMENTS = (*EXPERIMENTS, Experiment(
    NOISE, "Device noise: HQC-NBV on fake IBM devices (fast path), coverage and decisions", "",
    ("S1", "S2"), NOISE_ARMS, seeds=NOISE_SEEDS, max_views=6))
#: Id of the objective experiment (beyond the paper: its eq. 1 as the circuit's cost).
OBJECTIVE_ID = "E7"
_OBJ: dict[str, Any] = {"formulation": "objective"}
#: Arm labels of the objective experiment: the objective formulation's circuit with the
#: expectation (the paper's objective) and with CVaR (the formulation's default), its controls
#: on the same J and candidates (exact argmin, random shots), and the surrogate and the
#: planners of E5.
OBJ_MEAN, OBJ_CVAR, OBJ_EXACT, OBJ_RANDOM = ("Obj-mean", "Obj-CVaR", "Obj-exact",
                                             "Obj-random-shots")
OBJECTIVE_ARMS: tuple[Arm, ...] = (
    Arm(OBJ_MEAN, "hqc", {**_OBJ, "objective": {"cvar_alpha": None}}),
    Arm(OBJ_CVAR, "hqc", _OBJ),
    Arm(OBJ_EXACT, "hqc", {**_OBJ, "objective": {"solver": "exact"}}),
    Arm(OBJ_RANDOM, "hqc", {**_OBJ, "objective": {"solver": "random-shots"}}),
    _MAIN, _GREEDY, _TOUR, Arm(RH_NBV, "rhnbv"), Arm(FRONTIER, "frontier"),
)
# the held-out experiment (last) takes these arms too: the objective formulation on scenes it
# was never tuned on; the real maps (heldout_scenes with no generated scene) are E7's as well,
# for the target on them (those runs are shared with H)
EXPERIMENTS = (*EXPERIMENTS, Experiment(
    OBJECTIVE_ID, "Eq. 1 as the cost: the objective formulation, its controls and the planners",
    "", ("S1", "S2", "S3", "S4", *heldout_scenes(per_kind=0)), OBJECTIVE_ARMS,
    seeds=OBJECTIVE_SEEDS))

#: Id of the lookahead experiment (beyond the paper: two views chosen jointly).
LOOKAHEAD_ID = "E8"
_LA: dict[str, Any] = {"formulation": "lookahead"}
#: Its arms: the register circuit with inter-register entanglers, without them (intra) and
#: with none (NE-like), the exact pair argmin and random shots on the same pair cost, the
#: one-view objective planner and greedy, on S1-S3 (S4, its 80 views and the held-out scenes
#: with every control, and 10 seeds: ``benchmarks/bench_lookahead.py``, beyond the suite's
#: budget).
LOOKAHEAD_ARMS: tuple[Arm, ...] = (
    Arm("LA-inter", "hqc", _LA),
    Arm("LA-intra", "hqc", {**_LA, "lookahead": {"entanglers": "intra"}}),
    Arm("LA-none", "hqc", {**_LA, "lookahead": {"entanglers": "none"}}),
    Arm("LA-exact", "hqc", {**_LA, "objective": {"solver": "exact"}}),
    Arm("LA-random-shots", "hqc", {**_LA, "objective": {"solver": "random-shots"}}),
    Arm("Objective", "hqc", {"formulation": "objective"}),
    _GREEDY,
    _TOUR,
)
EXPERIMENTS = (*EXPERIMENTS, Experiment(
    LOOKAHEAD_ID, "Lookahead: two views planned jointly on two registers (beyond the paper)",
    "", ("S1", "S2", "S3"), LOOKAHEAD_ARMS, seeds=LOOKAHEAD_SEEDS))

#: Arms of the comparison experiments left out of the held-out one, for the suite's budget:
#: the expectation variant of the objective formulation (its default, CVaR, stays) and the
#: surrogate's exact control (E5 has it on S1-S4; the objective formulation's controls stay).
HELD_OUT_SKIPPED: tuple[str, ...] = (OBJ_MEAN, HQC_EXACT)
#: The held-out experiment's arms: :func:`heldout_arms` of the comparisons but
#: :data:`HELD_OUT_SKIPPED`, then the lookahead formulation (its default, LA-inter) and the
#: oracle bound (the cover every planner's views are set against).
HELD_OUT_ARMS: tuple[Arm, ...] = (
    *(a for a in heldout_arms(EXPERIMENTS) if a.label not in HELD_OUT_SKIPPED),
    LOOKAHEAD_ARMS[0], _ORACLE)
EXPERIMENTS = (*EXPERIMENTS, Experiment(
    HELD_OUT, "Held-out scenes: every planner on generated floors and real maps", "",
    heldout_scenes(), HELD_OUT_ARMS, seeds=HELD_OUT_SEEDS_PER_SCENE))

#: Id of the team experiment (beyond the paper: K robots on one map, the joint next views).
TEAM_ID = "TEAM"
#: Team sizes of every team arm, and the larger ones of the classical team planners only.
TEAM_ROBOTS: tuple[int, ...] = (1, 2, 4)
TEAM_ROBOTS_CLASSICAL: tuple[int, ...] = (8,)
#: Generated held-out scenes per kind in the team experiment (the first of H's), and its seeds.
TEAM_PER_KIND = 4
TEAM_SEEDS = 3
#: Arm names of the team experiment (an arm's label is ``<name>-K<robots>``).
(INDEPENDENT, INDEPENDENT_TOUR, COORDINATED, COORDINATED_GREEDY, JOINT_EXACT, JOINT_ANNEAL,
 HQC_TEAM, HQC_TEAM_EXACT) = (
    "Independent", "Independent-tour", "Coordinated", "Coordinated-greedy", "Joint-exact",
    "Joint-anneal", "HQC-team", "HQC-team-exact")
# the circuit's registers: 2 + 2 qubits a robot (16 at K = 4) and 10 Adam steps; the default
# 3 + 2 take about 46 s a round at K = 4 (benchmarks/bench_team.py), beyond the suite's budget
_HQC_TEAM: dict[str, Any] = {"formulation": "team", "iterations": 10,
                             "team": {"position_bits": 2, "heading_bits": 2}}
#: Every team arm by name: planner and options; the circuit arms run only at TEAM_ROBOTS.
TEAM_PLANNERS: Mapping[str, tuple[str, Mapping[str, Any]]] = {
    INDEPENDENT: ("independent", {}),
    INDEPENDENT_TOUR: ("independent", {"planner": "tour"}),
    COORDINATED: ("coordinated", {}),
    COORDINATED_GREEDY: ("coordinated-greedy", {}),
    JOINT_EXACT: ("joint-exact", {}),
    JOINT_ANNEAL: ("joint-anneal", {}),
    HQC_TEAM: ("hqc", _HQC_TEAM),
    HQC_TEAM_EXACT: ("hqc", {**_HQC_TEAM, "objective": {"solver": "exact"}}),
}
#: The team arms that also run at TEAM_ROBOTS_CLASSICAL (joint-exact's brute force ends at
#: K b = 24, and its CP-SAT fallback is beyond the suite's budget at 8 robots).
TEAM_CLASSICAL: tuple[str, ...] = (INDEPENDENT, INDEPENDENT_TOUR, COORDINATED, COORDINATED_GREEDY,
                                    JOINT_ANNEAL)


def team_label(name: str, robots: int) -> str:
    """The label of team arm ``name`` with ``robots`` robots (``"Coordinated-K4"``)."""
    return f"{name}-K{robots}"


def team_arms() -> tuple[Arm, ...]:
    """The team experiment's arms: every team planner at :data:`TEAM_ROBOTS`, the classical
    ones (:data:`TEAM_CLASSICAL`) at :data:`TEAM_ROBOTS_CLASSICAL` as well."""
    arms = [Arm(team_label(n, k), *TEAM_PLANNERS[n], robots=k)
            for k in TEAM_ROBOTS for n in TEAM_PLANNERS]
    arms += [Arm(team_label(n, k), *TEAM_PLANNERS[n], robots=k)
             for k in TEAM_ROBOTS_CLASSICAL for n in TEAM_CLASSICAL]
    return tuple(arms)


def _first_per_kind(scenes: Sequence[str], per_kind: int) -> tuple[str, ...]:
    """The first ``per_kind`` generated scenes of each kind, and every other scene."""
    taken: dict[str, int] = {}
    out = []
    for ref in scenes:
        kind = ref.split(":")[1] if ref.startswith("gen:") else ""
        if kind and taken.get(kind, 0) >= per_kind:
            continue
        taken[kind] = taken.get(kind, 0) + 1
        out.append(ref)
    return tuple(out)


EXPERIMENTS = (*EXPERIMENTS, Experiment(
    TEAM_ID, "Team exploration: K robots on one map, their next views chosen jointly", "",
    (*_first_per_kind(heldout_scenes(), TEAM_PER_KIND), "S4"), team_arms(), kind="team",
    seeds=TEAM_SEEDS, coverage_target=0.95))

#: The experiment identifiers of the table, in order.
EXPERIMENT_IDS: tuple[str, ...] = tuple(e.id for e in EXPERIMENTS)

#: PNG file names of the report's figures by experiment id; ``"<id>-metrics"`` names the
#: path-length and efficiency bars drawn beside that experiment's coverage figure, and
#: ``{scene}`` is filled in per scene.
FIGURE_NAMES: Mapping[str, str] = {
    "E1": "fig2_entanglement.png", "E2": "fig3_coherence.png", "E3": "fig4_convergence.png",
    "E4": "fig4_scaling.png", "E5": "fig6_comparison.png", "E5-metrics": "fig7_metrics.png",
    "E6": "fig5_samples_{scene}.png", HELD_OUT: "fig_heldout.png",
    f"{HELD_OUT}-metrics": "fig_heldout_metrics.png", NOISE: "fig_noise.png",
    "E7": "fig_objective.png", "E7-metrics": "fig_objective_metrics.png",
    LOOKAHEAD_ID: "fig_lookahead.png", TEAM_ID: "fig_team.png",
}


def default_experiments() -> tuple[Experiment, ...]:
    """A copy of :data:`EXPERIMENTS`: the paper's section-6 experiments and those beyond it.

    Notes
    -----
    - E1 entanglement ablation (Fig. 2): ansatz FA / NE / IG / EG, Hamiltonian CH, S1, S2.
    - E2 coherence ablation (Fig. 3): Hamiltonian CH / NC / SQX, ansatz FA, S1, S2.
    - E3 convergence (Fig. 4 left): the cost traces of E2's runs (same tasks).
    - E4 scaling (Fig. 4 right): HQC-NBV on S1-S4, with the oracle bound.
    - E5 comparison (Figs. 6, 7): HQC-NBV vs RH-NBV vs frontier on S1-S4, plus greedy, the
      oracle bound and HQC-NBV with the ``exact`` optimiser as the control.
    - E6 sample views (Fig. 5): panels of HQC-NBV's first seed on S1-S3.
    - T timing: planning time per view of HQC-NBV by engine (statevector, qiskit, aer).
    - H held-out (beyond the paper): every planner arm of E5 and E7 (but
      :data:`HELD_OUT_SKIPPED`) and E8's LA-inter on 36 generated scenes from the held-out
      seed range (12 each of rooms, maze, clutter) and the two shipped real maps, 3 seeds each,
      with the oracle bound.
    - N device noise (beyond the paper, which calls HQC-NBV NISQ-compatible but runs no
      device): HQC-NBV on the ``ibm`` engine's fast path, ideal / fake Torino (Heron) / fake
      Sherbrooke (Eagle) / Torino x0.5 and x2 noise / Torino with readout mitigation, and the
      objective formulation ideal / both devices / Torino x2, on S1 and S2 with three seeds and
      6 views; the decision-against-argmin rates and the faithful re-runs are the table of
      :mod:`hqcnbv.experiments.noise`.
    - E7 objective (beyond the paper): the ``hqc`` planner's objective formulation (eq. 1 as a
      diagonal cost over path-planned candidates) with ``<J>`` and with CVaR, its ``exact`` and
      ``random-shots`` controls on the same ``J``, the surrogate (HQC-NBV), greedy, RH-NBV and
      frontier, on S1-S4 and the two real maps.
    - E8 lookahead (beyond the paper): two views planned jointly on two registers, with
      inter-register entanglers, without them and with none, the exact pair argmin and random
      shots on the same pair cost, the one-view objective planner and greedy, on S1-S3 with 5
      seeds.

    Our planners greedy and tour (:data:`OURS_ARMS`, not in the paper) are arms of every
    experiment with greedy; tables and figures mark them as ours. E1-E6 start from the paper's
    fixed start poses, every other experiment from a random start per (scene, seed).
    """
    return copy.deepcopy(EXPERIMENTS)


def stand_in_experiments(planner: str = "random",
                         experiments: Sequence[Experiment] | None = None
                         ) -> tuple[Experiment, ...]:
    """The experiment table with every arm replaced by a stand-in planner (tests, smoke runs).

    Ids, labels, kinds and scenes are kept, so the claims, figures and report are exercised
    end to end; arm ``i`` of an experiment gets ``{"max_step": 1.0 + 0.75 * (i % 4),
    "tries": 20 + i}`` (options of the ``random`` planner) so that arms differ. Oracle arms
    are dropped; a team arm's robots run the stand-in independently.
    """
    out = []
    for e in experiments if experiments is not None else default_experiments():
        arms = tuple(_stand_in(a, planner, {"max_step": 1.0 + 0.75 * (i % 4), "tries": 20 + i},
                               team=e.kind == "team")
                     for i, a in enumerate(a for a in e.arms if a.planner != BOUND_PLANNER))
        out.append(replace(e, arms=arms))
    return tuple(out)


def _stand_in(arm: Arm, planner: str, options: Mapping[str, Any], *, team: bool) -> Arm:
    """A stand-in for ``arm``: ``planner`` with ``options``; in a team experiment, every
    robot runs it (the ``independent`` team planner)."""
    if not team:
        return Arm(arm.label, planner, options)
    return Arm(arm.label, "independent", {"planner": planner, "options": dict(options)},
               robots=arm.robots)
