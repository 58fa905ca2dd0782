"""``tvo reproduce``: the paper's two experiments recomputed from the shipped files."""

from __future__ import annotations

import argparse
from typing import Any

from ..options import add_json
from ..output import Outcome


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    repro = sub.add_parser("reproduce", help="recompute the paper's two experiments from the shipped files")
    add_json(repro)
    repro.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    from ...paper import reproduce

    result = reproduce()
    e1, e2 = result["experiment1"], result["experiment2"]

    def text() -> str:
        paper = e2["paper"]
        arrow = " -> ".join

        def row(name: str, ours: dict[str, Any], theirs: dict[str, Any]) -> str:
            return (
                f"  {name:<10}{arrow(theirs['nodes']):<31}{theirs['length']:>7}    "
                f"{arrow(ours['nodes']):<31}{ours['length']:>8.1f}"
            )

        change = (e2["with"]["length"] / e2["without"]["length"] - 1) * 100
        rows = [
            "Experiment 2: the building, cafeteria passage closed 11:30-13:30 (the paper's Table 1)",
            f"  {'':<10}{'paper: path':<31}{'length':>7}    {'tvo: path':<31}{'length':>8}",
            row("without", e2["without"], paper["without"]),
            row("with", e2["with"], paper["with"]),
            f"  {'ratio':<10}{'':<31}{paper['ratio']:>7.4f}    {'':<31}{e2['ratio']:>8.4f}  (detour +{change:.1f} %)",
            "",
            f"Experiment 1: the lab, obstacle {e1['t5']['active'][0] if e1['t5']['active'] else ''} placed at "
            f"{e1['placed']} for 20 min; start {tuple(e1['start'])}, goal {tuple(e1['goal'])}",
            f"  t = 5 min   {arrow(e1['t5']['nodes']):<22} {e1['t5']['length']:7.1f}  active: {', '.join(e1['t5']['active']) or 'none'}",
            f"  t = 25 min  {arrow(e1['t25']['nodes']):<22} {e1['t25']['length']:7.1f}  active: {', '.join(e1['t25']['active']) or 'none'}",
        ]
        return "\n".join(rows)

    return Outcome(result, text)
