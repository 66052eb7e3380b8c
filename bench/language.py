"""Language understanding of the offline (``symbolic``) planner on the instruction corpus.

Plans every line of the corpus (:mod:`leracs.planning.corpus`) in its setting's layout and
judges it (:func:`leracs.planning.corpus.judge.judge`): right when the goal read equals
the expected goal, or the plan reaches it in the symbolic model; a line that expects a
question is right when the planner asks and plans nothing. Prints ``goal_accuracy_dev``,
``goal_accuracy_test``, the accuracy per style on test, and every test failure with the
goal the planner produced (or its question).

    .venv/bin/python bench/language.py [--list test,fresh] [--lemmatiser simplemma]
        [--instructions FILE.tsv]

``--list`` names the splits whose failures are listed (default: ``dev``). The held-out
splits are read only as totals and per style; nobody tunes on their failures.

With ``--instructions`` (the TSV of ``leracs experiment validation --instructions``:
setting, scenario, instruction[, persona]) it also prints ``instructions_goal_rate``: the
share of rows whose first plan reaches the scenario's goal predicate in the symbolic
model (layout seed 0, ground-truth environment; no feedback rounds, no execution).
"""

from __future__ import annotations

import argparse
import collections
import json
import time
from pathlib import Path

from leracs.experiments.scenarios import predicted_outcome, scenario
from leracs.experiments.validation import read_instructions
from leracs.planning.corpus import SPLITS, CorpusLine, load_corpus
from leracs.planning.corpus.judge import judge, scene_of
from leracs.planning.symbolic import SymbolicPlanner, lemmas, read_instruction


def run(line: CorpusLine, planner: SymbolicPlanner) -> tuple[bool, bool, float, str]:
    """Whether the planner gets *line* right, whether it planned (did not only ask), the
    plan's wall time (ms), and what it produced (for the failure list)."""
    env, markers = scene_of(line.setting, line.seed)
    understanding = read_instruction(line.instruction, env, markers)
    start = time.perf_counter()
    plan = planner.plan(line.instruction, env, markers)
    plan_ms = (time.perf_counter() - start) * 1000.0
    ok = judge(line.goal, understanding.goal, plan, markers)
    planned = bool(plan.task_cohesion.task_sequence)
    if plan.question and not plan.task_cohesion.task_sequence:
        produced = f"question: {plan.question}"
    else:
        literals = [lit.model_dump(exclude_defaults=False) for lit in understanding.goal.literals]
        produced = json.dumps(literals) + (f" (question: {plan.question})" if plan.question else "")
    return ok, planned, plan_ms, produced


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--list", default="dev", help="splits whose failures are listed (comma-separated)")
    parser.add_argument("--lemmatiser", default=lemmas.LEMMATISER, help="lemminflect or simplemma")
    parser.add_argument("--instructions", type=Path, help="a validation instructions TSV to judge as well")
    args = parser.parse_args()
    listed = {name.strip() for name in args.list.split(",") if name.strip()}
    if listed - set(SPLITS):
        parser.error(f"unknown split in --list; choose from: {', '.join(SPLITS)}")
    lemmas.use_lemmatiser(args.lemmatiser)
    print(f"lemmatiser: {args.lemmatiser}")
    planner = SymbolicPlanner()
    planner.warm_up()
    if args.instructions is not None:
        rows = read_instructions(args.instructions)
        reached = 0
        for row in rows:
            env, markers = scene_of(row.setting)
            plan = planner.plan(row.instruction, env, markers)
            goal = scenario(row.setting, row.scenario).goal
            ok = bool(plan.task_cohesion.task_sequence) and goal.check(predicted_outcome(plan, markers)).ok
            reached += ok
            if not ok:
                print(f"MISS {row.setting}/{row.scenario} {row.instruction!r}: {plan.question or 'goal not reached'}")
        print(f"instructions_goal_rate: {reached / len(rows):.3f} ({reached}/{len(rows)})")
    times_ms: list[float] = []
    for split in SPLITS:
        lines = load_corpus(split)
        right = wrong = 0
        by_style: dict[str, list[int]] = collections.defaultdict(lambda: [0, 0])
        failures = []
        for line in lines:
            ok, planned, plan_ms, produced = run(line, planner)
            times_ms.append(plan_ms)
            right += ok
            wrong += planned and not ok
            by_style[line.style][0] += ok
            by_style[line.style][1] += 1
            if not ok:
                failures.append((line, produced))
        print(f"goal_accuracy_{split}: {right / len(lines):.3f}")
        print(f"wrong_goal_rate_{split}: {wrong / len(lines):.3f}")
        print(f"lines_{split}: {len(lines)}")
        if split != "dev" or split in listed:
            for style, (good, total) in sorted(by_style.items()):
                print(f"  style {style}: {good}/{total}")
        if split in listed:
            for line, produced in failures:
                expected = json.dumps([lit.model_dump() for lit in line.goal.literals]) or "a question"
                print(f"FAIL {split} {line.id} [{line.setting}/{line.style}] {line.instruction!r}")
                print(f"     expected {expected if line.goal.literals else 'a question'}")
                print(f"     produced {produced}")
    print(f"plan_ms: {sum(times_ms) / len(times_ms):.1f}")


if __name__ == "__main__":
    main()
