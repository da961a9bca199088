"""``hqcnbv circuit``: draw the variational ansatz with Qiskit's circuit drawer.

Examples
--------
``hqcnbv circuit --ansatz FA --layers 5 --qp 4 --out fa.png``

A ``.txt`` output (or a missing ``pylatexenc``, which Qiskit's matplotlib drawer needs) gives
the text drawing instead.
"""

from __future__ import annotations

import argparse
import importlib.util
import logging
import sys
from pathlib import Path
from typing import Any

from hqcnbv.errors import ConfigError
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
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Draw the circuit; returns the exit code."""
    try:
        layout = QubitLayout(args.qp)
    except ConfigError as exc:
        raise ConfigError(exc.message, source="--qp") from None
    try:
        ansatz = build_ansatz(layout, variant=args.ansatz, layers=args.layers,
                              order=args.order, barriers=True)
    except ConfigError as exc:
        raise ConfigError(exc.message, source=f"--{exc.field or 'ansatz'}") from None
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    text = out.suffix.lower() == ".txt"
    if not text and importlib.util.find_spec("pylatexenc") is None:
        out = out.with_suffix(".txt")
        text = True
        sys.stderr.write("hqcnbv: circuit: pylatexenc is not installed (needed by Qiskit's "
                         f"matplotlib drawer); writing the text drawing to {out}\n")
    if text:
        drawing = ansatz.circuit.draw(output="text", fold=args.fold)
        out.write_text(str(drawing) + "\n", encoding="utf-8")
    else:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = ansatz.circuit.draw(output="mpl", fold=args.fold)
        fig.savefig(out, dpi=150, bbox_inches="tight")
        plt.close(fig)
    sys.stdout.write(f"{out}: {args.ansatz}, {ansatz.n_qubits} qubits, {args.layers} layers, "
                     f"{ansatz.n_params} parameters, "
                     f"{ansatz.circuit.count_ops().get('cx', 0)} CNOTs\n")
    return 0
