"""``hqcnbv circuit``: draw the variational ansatz with Qiskit's circuit drawer, or compiled for
an IBM backend.
"""

from __future__ import annotations

import argparse
import importlib.util
import logging
import sys
from typing import Any

from hqcnbv.cli.scenes import image_formats
from hqcnbv.errors import ConfigError
from hqcnbv.foundation.io import atomic_path, check_output_file, write_text_atomic
from hqcnbv.quantum.ansatz import ANSATZ_ORDERS, ANSATZ_VARIANTS, build_ansatz
from hqcnbv.quantum.encoding import QubitLayout

__all__ = ["register", "run"]

log = logging.getLogger(__name__)


def register(subparsers: Any) -> None:
    """Add the ``circuit`` subcommand."""
    p = subparsers.add_parser(
        "circuit", help="draw the variational ansatz (Qiskit drawer)",
        description="Draw the HQC-NBV ansatz circuit to an image (matplotlib) or text file.")
    p.add_argument("--ansatz", choices=ANSATZ_VARIANTS, default="FA",
                   help="ansatz variant: FA full, NE no CNOTs, IG intra-group only, "
                        "EG inter-group only (default: FA)")
    p.add_argument("--layers", type=int, default=5, help="number of layers L (default: 5)")
    p.add_argument("--qp", type=int, default=4,
                   help="qubits per parameter q_p; n = 2 + 2(q_p-2) + q_p (default: 4)")
    p.add_argument("--order", choices=ANSATZ_ORDERS, default="ry-ent-rx",
                   help="gate order inside a layer (default: ry-ent-rx, the paper's text)")
    p.add_argument("--out", default="circuit.png",
                   help="output file; .txt gives the text drawing (default: circuit.png)")
    p.add_argument("--fold", type=int, default=-1,
                   help="fold the drawing after this many columns; -1 never (default: -1)")
    p.add_argument("--backend", default=None, metavar="NAME",
                   help="compile for this IBM backend first (fake_torino, fake_sherbrooke, "
                        "... or a real one through the saved account) and print the compiled "
                        "circuit's depth, gate counts and layout")
    p.add_argument("--optimization-level", type=int, default=3, metavar="N",
                   help="preset pass manager level 0-3 with --backend (default: 3, the ibm "
                        "engine's)")
    p.add_argument("--seed-transpiler", type=int, default=0, metavar="N",
                   help="first transpiler seed with --backend (default: 0)")
    p.add_argument("--transpile-trials", type=int, default=4, metavar="K",
                   help="with --backend: compile with K seeds and keep the highest estimated "
                        "success probability, as the ibm engine does (default: 4)")
    p.set_defaults(func=run)


def _compiled(args: argparse.Namespace, ansatz: Any) -> tuple[Any, list[str]]:
    """The compiled circuit (on its used qubits) and the lines describing it."""
    from hqcnbv.quantum.engines.ibm import IBMEngine, IBMOptions
    from hqcnbv.quantum.engines.ibm.compiler import unsupported_operations
    from hqcnbv.quantum.engines.ibm.fast import estimated_fidelity

    flags = {"backend": "--backend", "optimization_level": "--optimization-level",
             "seed_transpiler": "--seed-transpiler", "transpile_trials": "--transpile-trials"}
    try:
        engine = IBMEngine(IBMOptions(backend=args.backend,
                                      optimization_level=args.optimization_level,
                                      seed_transpiler=args.seed_transpiler,
                                      transpile_trials=args.transpile_trials))
        compiled = engine.compile(ansatz)
    except ConfigError as exc:
        raise ConfigError(exc.message, source=flags.get(exc.field or "", "--backend")) from None
    rec = engine.describe(compiled)["backend"]
    measured = compiled.measurement_circuit("Z" * ansatz.n_qubits)
    bad = unsupported_operations(measured, engine.backend.target)
    counts = ", ".join(f"{k} {v}" for k, v in sorted(compiled.gate_counts.items(),
                                                      key=lambda kv: -kv[1]))
    lines = [
        f"backend: {rec['name']} {rec['version']} ({rec['family'] or 'unknown family'}, "
        f"{rec['num_qubits']} qubits, basis {', '.join(rec['basis_gates'])})",
        f"optimization level {compiled.optimization_level}, transpiler seed "
        f"{compiled.seed_transpiler} (best of {args.transpile_trials})",
        f"depth: {compiled.depth} (with the measurement: {measured.depth()})",
        f"gates: {sum(compiled.gate_counts.values())} ({counts})",
        f"two-qubit gates: {compiled.two_qubit_gates}",
        f"layout (logical qubit i -> physical): initial {list(compiled.initial_layout)}, "
        f"final {list(compiled.final_layout)}",
        f"estimated success probability (product of 1 - calibrated gate error): "
        f"{estimated_fidelity(compiled.gate_errors):.4f}",
        "every operation native on its qubits" if not bad
        else f"NOT native: {bad[:5]}",
    ]
    return measured, lines


def run(args: argparse.Namespace) -> int:
    """Draw the circuit; returns the exit code.

    Notes
    -----
    ``hqcnbv circuit --ansatz FA --layers 5 --qp 4 --out fa.png`` draws the ansatz.
    ``hqcnbv circuit --backend fake_torino --out torino.txt`` compiles it for an IBM backend (the
    ``ibm`` engine's compilation), prints its depth, native gate counts, two-qubit gate count,
    layout and estimated success probability, and draws the compiled circuit on the physical
    qubits it uses. A ``.txt`` output (or a missing ``pylatexenc``, which Qiskit's matplotlib
    drawer needs) gives the text drawing instead.
    """
    try:
        layout = QubitLayout.paper(args.qp)
    except ConfigError as exc:
        raise ConfigError(exc.message, source="--qp") from None
    try:
        # barriers only in the logical drawing: compiled, they would block optimisation and
        # the engine compiles the ansatz without them
        ansatz = build_ansatz(layout, variant=args.ansatz, layers=args.layers,
                              order=args.order, barriers=args.backend is None)
    except ConfigError as exc:
        flag = {"qubits": "--qp", "layers": "--layers", "order": "--order",
                "variant": "--ansatz"}.get(exc.field or "", "--ansatz")
        raise ConfigError(exc.message, source=flag) from None
    out = check_output_file(args.out, flag="--out", suffixes=("txt", *image_formats()))
    circuit = ansatz.circuit
    lines: list[str] = []
    if args.backend is not None:
        circuit, lines = _compiled(args, ansatz)
    text = out.suffix.lower() == ".txt"
    if not text and importlib.util.find_spec("pylatexenc") is None:
        out = out.with_suffix(".txt")
        text = True
        sys.stderr.write("hqcnbv: circuit: pylatexenc is not installed (needed by Qiskit's "
                         f"matplotlib drawer); writing the text drawing to {out}\n")
    if text:
        drawing = circuit.draw(output="text", fold=args.fold, idle_wires=False)
        write_text_atomic(out, str(drawing) + "\n")
    else:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = circuit.draw(output="mpl", fold=args.fold, idle_wires=False)
        with atomic_path(out) as tmp:
            fig.savefig(tmp, dpi=150, bbox_inches="tight")  # format from the suffix
        plt.close(fig)
    sys.stdout.write(f"{out}: {args.ansatz}, {ansatz.n_qubits} qubits, {args.layers} layers, "
                     f"{ansatz.n_params} parameters, "
                     f"{ansatz.circuit.count_ops().get('cx', 0)} CNOTs\n")
    for line in lines:
        sys.stdout.write(line + "\n")
    return 0
