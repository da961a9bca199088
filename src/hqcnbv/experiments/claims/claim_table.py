"""The claims table: the paper's eleven quantitative claims (1-11) and the targets beyond the
paper (12-26), what they read and how they are checked.
"""

from __future__ import annotations

from collections.abc import Sequence

from hqcnbv.experiments.claims import checks, lookahead, objective, team
from hqcnbv.experiments.claims.rules import ClaimData, ClaimResult, ClaimSpec
from hqcnbv.experiments.experiment_table import (
    CLASSICAL,
    COORDINATED,
    COORDINATED_GREEDY,
    EXPERIMENTS,
    FRONTIER,
    GREEDY,
    HELD_OUT,
    HQC_NBV,
    INDEPENDENT,
    JOINT_ANNEAL,
    JOINT_EXACT,
    LOOKAHEAD_ID,
    OBJ_CVAR,
    OBJ_EXACT,
    OBJ_RANDOM,
    OBJECTIVE_ID,
    RH_NBV,
    TEAM_ID,
    TOUR,
    team_label,
)
from hqcnbv.experiments.results import Results

__all__ = ["CLAIMS", "evaluate_claims", "subject_of"]

_S12 = ("S1", "S2")
#: Arms of the comparison claims' context rows: ours, not the paper's (never in a verdict).
_OURS = (GREEDY, TOUR)
_S123 = ("S1", "S2", "S3")

#: The claims, in the paper's order.
CLAIMS: tuple[ClaimSpec, ...] = (
    ClaimSpec(1, "Fig. 2", "NE needs 31.58 % (S1) and 52.63 % (S2) more views than FA to reach "
              "90 %", "E1", ("FA", "NE"), _S12, {"level": 0.9, "S1": 31.58, "S2": 52.63},
              checks.more_views_to_level),
    ClaimSpec(2, "Fig. 2", "IG beats EG, and EG beats NE, on S1 and S2", "E1", ("IG", "EG", "NE"),
              _S12, {}, checks.coverage_order),
    ClaimSpec(3, "Fig. 3", "NC never exceeds 86 % on S1 and averages 75 % on S2; SQX is in "
              "between", "E2", ("CH", "NC", "SQX"), _S12, {"max": 86, "mean": 75},
              checks.coherence_ceiling),
    ClaimSpec(4, "Fig. 4 (left)", "CH reaches a lower final cost in fewer iterations than NC and "
              "SQX (ours: gap to each Hamiltonian's exact ground energy normalised by the "
              "initial gap, per-run mean over all planning steps; smoothing window "
              "{smooth_window})", "E3", ("CH", "NC", "SQX"), _S12, {}, checks.convergence),
    ClaimSpec(5, "Fig. 4 (right)", "S1-S3 are explored within 15 views; S4 needs 56 views, "
              "about 4x (ours: 'explored' = 90 % coverage)", "E4", (HQC_NBV,),
              ("S1", "S2", "S3", "S4"),
              {"level": 0.9, "views": 15, "last_views": 56, "ratio": 4, "ratio_tol": 1},
              checks.scaling),
    ClaimSpec(6, "Fig. 6 (a)", "S1: 95.8 % within 16 views, where the classical methods reach "
              "at most 80.6 % with 16", "E5", (HQC_NBV, *CLASSICAL), ("S1",),
              {"views": 16, "coverage": 95.8, "others": 80.6}, checks.coverage_lead, _OURS),
    ClaimSpec(7, "Fig. 6 (b)", "S2: 95.5 % in 11 views, where RH-NBV needs almost twice the "
              "views for 82.4 %", "E5", (HQC_NBV, RH_NBV), ("S2",),
              {"views": 11, "coverage": 95.5, "level": 0.824}, checks.coverage_and_views, _OURS),
    ClaimSpec(8, "Fig. 6 (c)", "S3: frontier stops early, near 83.6 %; HQC reaches 92.2 % "
              "within 13 views", "E5", (HQC_NBV, FRONTIER), ("S3",),
              {"stopper": 83.6, "views": 13, "coverage": 92.2}, checks.stops_early, _OURS),
    ClaimSpec(9, "Fig. 7 (a)", "Path length 20.2-42.8 % shorter than RH-NBV (S2: 32 against 56 "
              "units) (ours: path to the highest coverage, at most {stop_pct} %, that every run "
              "compared reached)", "E5", (HQC_NBV, RH_NBV), _S123,
              {"range": (20.2, 42.8), "S2": (32, 56)}, checks.path_reduction, _OURS),
    ClaimSpec(10, "Fig. 7 (b)", "Exploration efficiency (coverage per unit of path) 7.9-49.2 % "
              "higher than the classical methods (ours: at the common coverage level)", "E5",
              (HQC_NBV, *CLASSICAL), _S123, {"range": (7.9, 49.2)}, checks.efficiency_gain,
              _OURS),
    ClaimSpec(11, "Fig. 6", "HQC varies less across runs in views 5-10", "E5",
              (HQC_NBV, *CLASSICAL), _S123, {"views": (5, 10)}, checks.spread_over_seeds, _OURS),
)


_S1234 = ("S1", "S2", "S3", "S4")
#: The paper's view budgets of S1-S4 (Figs. 4 and 6).
_BUDGETS = {"S1": 16, "S2": 11, "S3": 13, "S4": 56}
#: The objective formulation's targets (beyond the paper), on E7's runs.
CLAIMS = (*CLAIMS,
    ClaimSpec(12, "", "Objective formulation: the decision equals the argmin of J in at least "
              "90 % of steps (statevector engine, default budget)", OBJECTIVE_ID, (OBJ_CVAR,),
              _S1234, {"rate": 0.9}, objective.argmin_rate, subject=OBJ_CVAR),
    ClaimSpec(13, "", "Objective formulation: its decision = argmin rate beats the random-shots "
              "control's (as many uniform used codes as the circuit's shots, the lowest J kept)",
              OBJECTIVE_ID, (OBJ_CVAR, OBJ_RANDOM), _S1234, {}, objective.argmin_rate_beats,
              subject=OBJ_CVAR),
    ClaimSpec(14, "", "Objective formulation: coverage after the paper's budgets (S1@16, S2@11, "
              "S3@13, S4@56) at least greedy's", OBJECTIVE_ID, (OBJ_CVAR, GREEDY), _S1234,
              {"metric": "coverage", "views": _BUDGETS, "direction": 1}, objective.at_least,
              subject=OBJ_CVAR),
    ClaimSpec(15, "", "Objective formulation: path length to 90 % coverage at most greedy's",
              OBJECTIVE_ID, (OBJ_CVAR, GREEDY), _S1234,
              {"metric": "path", "level": 0.9, "direction": -1}, objective.at_least,
              subject=OBJ_CVAR),
    ClaimSpec(16, "", "Objective formulation: it never stops while a reachable frontier exists "
              "(no run ends before its budget and target with frontiers_left > 0; the exact "
              "control on the same J too)", OBJECTIVE_ID,
              (OBJ_CVAR, OBJ_EXACT), (*_S1234, "map:depot", "map:tb3_sandbox"), {},
              objective.never_stalls, subject=OBJ_CVAR),
    ClaimSpec(17, "", "Objective formulation: on the shipped real maps it reaches 95 % of "
              "greedy's coverage within greedy's view count + 20 %", OBJECTIVE_ID,
              (OBJ_CVAR, GREEDY), ("map:depot", "map:tb3_sandbox"),
              {"share": 0.95, "factor": 1.2}, objective.within_views_of, subject=OBJ_CVAR),
    ClaimSpec(18, "", "Objective formulation: a planning step takes at most 50 ms (median, S1, "
              "statevector, default budget)", OBJECTIVE_ID, (OBJ_CVAR,), ("S1",), {"ms": 50},
              objective.step_time, subject=OBJ_CVAR),
)

#: The lookahead experiment's scenes and arms (beyond the paper), on E8's runs.
_E8 = next(e for e in EXPERIMENTS if e.id == LOOKAHEAD_ID)
LA_INTER, LA_INTRA, LA_OBJECTIVE = "LA-inter", "LA-intra", "Objective"
CLAIMS = (*CLAIMS,
    ClaimSpec(19, "", "Lookahead formulation: it needs fewer views than the one-view objective "
              "planner to reach 90 % and 95 % coverage", LOOKAHEAD_ID, (LA_INTER, LA_OBJECTIVE),
              _E8.scenes, {"levels": (0.9, 0.95)}, lookahead.fewer_views, subject=LA_INTER),
    ClaimSpec(20, "", "Lookahead formulation: it needs fewer views than greedy to reach 90 % "
              "and 95 % coverage", LOOKAHEAD_ID, (LA_INTER, GREEDY), _E8.scenes,
              {"levels": (0.9, 0.95)}, lookahead.fewer_views, subject=LA_INTER),
    ClaimSpec(21, "", "Lookahead formulation: with the entanglers between the two registers "
              "its decision equals the exact pair argmin in more steps than without them "
              "(context: the effect on views to 90 %)", LOOKAHEAD_ID, (LA_INTER, LA_INTRA),
              _E8.scenes, {"level": 0.9}, lookahead.argmin_rate_gain, subject=LA_INTER),
    ClaimSpec(22, "", "Lookahead formulation: a planning step takes at most 500 ms (median, S1, "
              "statevector, default budget)", LOOKAHEAD_ID, (LA_INTER,), ("S1",), {"ms": 500},
              objective.step_time, subject=LA_INTER),
)

_H = next(e for e in EXPERIMENTS if e.id == HELD_OUT)
#: The claims read on the held-out scenes, pooled with the cluster bootstrap.
CLAIMS = (*CLAIMS,
    ClaimSpec(23, "", "Objective formulation on the held-out scenes: coverage after 40 views "
              "above greedy's (pooled over scenes, cluster interval)", HELD_OUT,
              (OBJ_CVAR, GREEDY), _H.scenes, {"views": 40}, objective.pooled_at_least,
              subject=OBJ_CVAR),
    ClaimSpec(24, "", "Lookahead formulation on the held-out scenes: coverage after 40 views "
              "above greedy's (pooled over scenes, cluster interval)", HELD_OUT,
              (LA_INTER, GREEDY), _H.scenes, {"views": 40}, objective.pooled_at_least,
              subject=LA_INTER),
)

_TEAM_SCENES = next(e for e in EXPERIMENTS if e.id == TEAM_ID).scenes


def _team_pairs(*pairs: tuple[str, str, int]) -> tuple[str, ...]:
    """The arm labels of ``(first, second, K)`` pairs, flat: first and second at each ``K``."""
    return tuple(team_label(n, k) for first, second, k in pairs for n in (first, second))


#: The team claims (the team-exploration targets), on TEAM's runs.
CLAIMS = (*CLAIMS,
    ClaimSpec(25, "", "Team: coordinated exploration (Burgard, over the greedy robots' own "
              "viewpoints) reaches 95 % coverage in a shorter makespan than independent greedy "
              "robots at K = 2 and 4 (pooled over scenes, cluster interval)",
              TEAM_ID, _team_pairs((COORDINATED_GREEDY, INDEPENDENT, 2),
                                   (COORDINATED_GREEDY, INDEPENDENT, 4)),
              _TEAM_SCENES, {"level": 0.95}, team.shorter_makespan,
              subject=team_label(COORDINATED_GREEDY, 2)),
    ClaimSpec(26, "", "Team: joint optimisation of the round (joint-exact; joint-anneal at K = "
              "8) reaches 95 % coverage in a shorter makespan than coordinated (pooled over "
              "scenes, cluster interval)", TEAM_ID,
              _team_pairs((JOINT_EXACT, COORDINATED, 2), (JOINT_EXACT, COORDINATED, 4),
                          (JOINT_ANNEAL, COORDINATED, 8)),
              _TEAM_SCENES, {"level": 0.95}, team.shorter_makespan,
              subject=team_label(JOINT_EXACT, 2)),
)


def evaluate_claims(results: Results, *, stop_level: float = 0.95,
                    claims: Sequence[ClaimSpec] | None = None) -> list[ClaimResult]:
    """Check every claim of ``claims`` (default :data:`CLAIMS`) against ``results``."""
    out = []
    for spec in claims if claims is not None else CLAIMS:
        ours, found, values = spec.check(ClaimData(results, spec.experiment, stop_level), spec)
        out.append(ClaimResult(spec.number, spec.figure, spec.statement(stop_level), ours,
                               tuple(found), values, spec.experiment, subject_of(spec)))
    return out


def subject_of(spec: ClaimSpec) -> str:
    """The arm a claim is about: its ``subject``, else the paper's planner for an experiment of
    the paper (one with a figure), else its first arm."""
    if spec.subject:
        return spec.subject
    paper = {e.id for e in EXPERIMENTS if e.figure}
    return HQC_NBV if spec.experiment in paper else (spec.arms[0] if spec.arms else "")
