"""Writes the dev and test splits of the dialogue corpus (run once; the output is package data).

Each dialogue is a hand-written pattern of 2-4 user turns (an instruction, then answers,
corrections, additions, removals, confirmations, approvals in words or follow-ups after
the plan ran) over one setting's objects, worded in one style of the instruction corpus.
All dialogues are drawn with ``random.Random(2027)``, then split once at random (half
test) before the dialogue reader was tuned; the fresh split is written elsewhere.

    python bench/data/make_dialogues.py OUT_DIR
"""

from __future__ import annotations

import json
import random
import re
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

Lit = dict[str, object]


def inside(o: str, c: str) -> Lit:
    return {"type": "inside", "object": [o], "container": [c]}


def on(o: str, s: str) -> Lit:
    return {"type": "on_top", "object": [o], "support": [s]}


def hand(o: str) -> Lit:
    return {"type": "hand_over", "object": [o]}


def opened(h: str) -> Lit:
    return {"type": "drawer_open", "holder": [h]}


QUESTION = {"literals": [], "question": "the robot asks or explains what it can do"}


@dataclass(frozen=True)
class Obj:
    id: str
    colour: str
    kind: str  # cube, rectangle, case, fuse, holder
    words: tuple[str, ...]  # other ways to name it


BLOCKS = {
    "simple": [
        Obj("3", "red", "cube", ("red block", "red one")),
        Obj("4", "blue", "cube", ("blue block", "blue one")),
    ],
    "complex": [
        Obj("3", "red", "cube", ("red block",)),
        Obj("4", "blue", "cube", ("blue block",)),
        Obj("5", "yellow", "rectangle", ("yellow block", "yellow brick")),
        Obj("0", "green", "rectangle", ("green block", "green brick")),
    ],
}
CASES = [Obj("2", "red", "case", ("red box", "red container")), Obj("1", "blue", "case", ("blue box", "blue bin"))]


def name(o: Obj, style: str, rng: random.Random) -> str:
    """How a speaker of *style* names *o*."""
    if style == "expert":
        return f"marker {o.id}" if rng.random() < 0.5 else f"the {o.kind} {o.id}"
    if style in ("child", "terse", "british") and o.words and rng.random() < 0.5:
        return "the " + rng.choice(o.words)
    return f"the {o.colour} {o.kind}"


# ---- styles: how a plain turn is worded -------------------------------------------------------
TYPOS = {"the": "teh", "put": "pu", "case": "csae", "cube": "cueb", "blue": "bleu", "into": "inot", "give": "giv"}


def styled(text: str, style: str, rng: random.Random, first: bool) -> str:
    t = text
    if style == "typo":
        words = t.split()
        typoable = [i for i, w in enumerate(words) if w.lower().strip(",.") in TYPOS]
        if typoable:
            i = rng.choice(typoable)
            words[i] = TYPOS[words[i].lower().strip(",.")]
        return " ".join(words).lower()
    if style == "child":
        return t.lower().rstrip(".") + rng.choice(["", " pleeease", " ok", "!!"])
    if style == "nopunct":
        return re.sub(r"[.,!?;:]", "", t).lower()
    if style == "terse":
        return re.sub(r"\b(the|a|please|now)\b\s*", "", t, flags=re.IGNORECASE).strip().rstrip(".")
    if style == "emoticon":
        return t.rstrip(".") + rng.choice([" :)", " :-)", " ;)", " :D"])
    if style == "filler":
        return rng.choice(["so, like, ", "um, ", "ok so ", "well, "]) + t[0].lower() + t[1:]
    if style == "polite":
        return t.rstrip(".") + rng.choice([", please.", ", thank you.", " please, thanks."])
    if style == "formal" and first:
        return "Please " + t[0].lower() + t[1:]
    if style == "question" and first:
        return "Could you " + t[0].lower() + t[1:].rstrip(".") + "?"
    if style == "newcomer" and first:
        return "Um, could you maybe " + t[0].lower() + t[1:].rstrip(".") + "?"
    if style == "wish" and first:
        return "I'd like you to " + t[0].lower() + t[1:]
    if style == "british":
        return t.rstrip(".") + rng.choice([", cheers.", ", ta.", "."])
    if style == "rambling" and first:
        return t.rstrip(".") + ", I think that would be best for now, if that's alright."
    return t


PER_STYLE = 16
#: The kinds each style's dialogues are drawn in, in turn (corrections, answers and follow-ups twice).
ROUND = ("correction", "answer", "follow_up", "addition", "removal", "approval", "confirmation", "constraint",
         "new", "reorder", "correction", "answer", "follow_up", "removal", "addition", "approval")  # fmt: skip
STYLES = (
    "plain", "expert", "child", "wish", "newcomer", "typo", "formal", "question", "british",
    "terse", "filler", "emoticon", "rambling", "nopunct", "polite", "goal",
)  # fmt: skip


@dataclass(frozen=True)
class Dialogue:
    kind: str
    turns: list[str]
    goal: dict[str, object]
    raw: set[int]  # turns kept as written (approvals, answers of the "goal" style)


Pattern = Callable[[str, random.Random, str], Iterator[Dialogue]]


def _pair(rng: random.Random, setting: str) -> tuple[Obj, Obj]:
    a, b = rng.sample(BLOCKS[setting], 2)
    return a, b


def _cases(rng: random.Random) -> tuple[Obj, Obj]:
    c1, c2 = rng.sample(CASES, 2)
    return c1, c2


def blocks_patterns(setting: str, rng: random.Random, style: str) -> Iterator[Dialogue]:
    a, b = _pair(rng, setting)
    c1, c2 = _cases(rng)
    A, B, C1, C2 = (name(o, style, rng) for o in (a, b, c1, c2))
    put = f"Put {A} in {C1}." if style != "goal" else f"{A[0].upper() + A[1:]} should end up in {C1}."
    # corrections: destination, object
    for fb in [f"No, into {C2}.", f"no, {C2}", f"Wait, put it in {C2} instead.", "Use the other case.",
               f"Wrong one, I want it in {C2}.", f"Sorry, I meant {C2}.", f"Not {C1}, {C2}.",
               f"It should be in {C2}."]:  # fmt: skip
        yield Dialogue("correction", [put, fb], {"literals": [inside(a.id, c2.id)]}, set())
    for fb in [f"Sorry, I meant {B}.", f"No, {B}.", f"Not {A}, {B}.", f"Use {B} instead of {A}."]:
        yield Dialogue("correction", [put, fb], {"literals": [inside(b.id, c1.id)]}, set())
    if a.kind == b.kind:
        yield Dialogue("correction", [put, f"the other {a.kind}"], {"literals": [inside(b.id, c1.id)]}, set())
    # additions
    for fb in [f"And also {B} into {C2}.", f"Then {B} into {C2}.", f"Also put {B} in {C2}."]:
        yield Dialogue("addition", [put, fb], {"literals": [inside(a.id, c1.id), inside(b.id, c2.id)]}, set())
    for fb in [f"Then hand me {B}.", f"And give me {B} after that.", f"Also pass me {B}."]:
        yield Dialogue("addition", [put, fb], {"literals": [inside(a.id, c1.id), hand(b.id)]}, set())
    yield Dialogue("addition", [put, f"{B} too."], {"literals": [inside(a.id, c1.id), inside(b.id, c1.id)]}, set())
    # removals
    both = f"Put {A} in {C1} and {B} in {C2}."
    for fb in [f"Leave {B} where it is.", "Only the first part.", f"Don't move {B}.", f"Skip {B}."]:
        yield Dialogue("removal", [both, fb], {"literals": [inside(a.id, c1.id)]}, set())
    handed = f"Put {A} in {C1} and give me {B}."
    for fb in ["Skip the hand-over.", "Don't give me anything.", "Forget the hand-over."]:
        yield Dialogue("removal", [handed, fb], {"literals": [inside(a.id, c1.id)]}, set())
    yield Dialogue("removal", [handed, f"Don't put {A} in {C1}."], {"literals": [hand(b.id)]}, set())
    # reorder (the same goal; the order is the robot's to change)
    for fb in [f"{b.colour} first", f"Do {B} first."]:
        yield Dialogue("reorder", [both, fb], {"literals": [inside(a.id, c1.id), inside(b.id, c2.id)]}, set())
    # constraint on a choice
    any_block = "Give me a block." if setting == "simple" else "Give me one of the cubes."
    cubes = [o for o in BLOCKS[setting] if o.kind == "cube"]
    first, other = rng.sample(cubes, 2)
    for fb in [
        f"Not the {first.colour} one.",
        f"not {name(first, style, rng)}",
        f"Anything but the {first.colour} one.",
    ]:
        yield Dialogue("constraint", [any_block, fb], {"literals": [hand(other.id)]}, set())
    # confirmations
    stack = "Stack the two cubes." if style != "expert" else "Stack cube 3 and cube 4."
    top, bottom = rng.sample(cubes, 2)
    for fb in [f"{top.colour} on top", f"{bottom.colour} at the bottom", f"The {top.colour} one goes on top."]:
        yield Dialogue("confirmation", [stack, fb], {"literals": [on(top.id, bottom.id)]}, set())
    for fb in [f"Yes, {C1}.", f"Right, {A} goes in {C1}."]:
        yield Dialogue("confirmation", [put, fb], {"literals": [inside(a.id, c1.id)]}, set())
    # approvals in words
    for fb in ["yes", "ok", "looks good", "go ahead", "do it", "Yes, do it.", "sounds good, go"]:
        yield Dialogue("approval", [put, fb], {"literals": [inside(a.id, c1.id)]}, {1})
    yield Dialogue("approval", [put, f"no, {C2}", "ok go ahead"], {"literals": [inside(a.id, c2.id)]}, {2})
    # new instructions
    for fb in [f"Forget that. Hand me {B}.", f"Start over: give me {B}.", f"Never mind, just give me {B}."]:
        yield Dialogue("new", [put, fb], {"literals": [hand(b.id)]}, set())
    # follow-ups after the plan ran
    go = rng.choice(["go ahead", "ok", "yes", "do it"])
    for fb in ["Now give it to me.", "now hand it over", "Give it back to me."]:
        yield Dialogue("follow_up", [put, go, fb], {"literals": [hand(a.id)]}, {1})
    for fb in [f"Do the same with {B}.", f"Now {B} too.", f"Same for {B}."]:
        yield Dialogue("follow_up", [put, go, fb], {"literals": [inside(b.id, c1.id)]}, {1})
    if a.kind == b.kind:
        yield Dialogue("follow_up", [put, go, "And the other one too."], {"literals": [inside(b.id, c1.id)]}, {1})
    yield Dialogue("follow_up", [put, go, "Put it back."], QUESTION, {1})


def answer_patterns(setting: str, rng: random.Random, style: str) -> Iterator[Dialogue]:
    cubes = [o for o in BLOCKS[setting] if o.kind == "cube"]
    x = rng.choice(cubes)
    c1, c2 = _cases(rng)
    asked = f"Put the cube in {name(c1, style, rng)}."
    for ans in [
        f"the {x.colour} one",
        f"marker {x.id}",
        x.colour,
        f"I mean the {x.colour} cube",
        f"{name(x, style, rng)}",
    ]:
        yield Dialogue("answer", [asked, ans], {"literals": [inside(x.id, c1.id)]}, set())
    yield Dialogue("answer", [asked, "hmm", f"the {x.colour} one"], {"literals": [inside(x.id, c1.id)]}, {1})
    yield Dialogue("answer", [asked, "", f"marker {x.id}"], {"literals": [inside(x.id, c1.id)]}, {1})
    where = f"Put {name(x, style, rng)} in the case."
    for ans in [f"the {c2.colour} one", f"into the {c2.colour} case", f"marker {c2.id}", f"in {name(c2, style, rng)}"]:
        yield Dialogue("answer", [where, ans], {"literals": [inside(x.id, c2.id)]}, set())
    for ans in [f"the {x.colour} one", f"{x.colour}"]:
        yield Dialogue("answer", ["Give me the block." if setting == "simple" else "Give me the cube.", ans],
                       {"literals": [hand(x.id)]}, set())  # fmt: skip
    if setting == "complex":
        r = [o for o in BLOCKS[setting] if o.kind == "rectangle"]
        both = f"Put both long pieces into {name(c1, style, rng)}."
        for ans in ["I mean the yellow rectangle and the green rectangle", "the yellow and the green rectangle",
                    "the rectangles", "the two rectangles", "marker 5 and marker 0"]:  # fmt: skip
            yield Dialogue("answer", [both, ans], {"literals": [inside(r[0].id, c1.id), inside(r[1].id, c1.id)]}, set())
        y = rng.choice(r)
        one = f"Put the long piece in {name(c1, style, rng)}."
        for ans in [f"the {y.colour} one", f"marker {y.id}", f"sorry, the {y.colour} rectangle"]:
            yield Dialogue("answer", [one, ans], {"literals": [inside(y.id, c1.id)]}, set())
        stack = "Put the rectangle on the cube."
        yield Dialogue("answer", [stack, f"the {y.colour} one", f"the {x.colour} one"],
                       {"literals": [on(y.id, x.id)]}, set())  # fmt: skip
        yield Dialogue("answer", [stack, f"marker {y.id} on marker {x.id}"], {"literals": [on(y.id, x.id)]}, set())


def fuse_patterns(setting: str, rng: random.Random, style: str) -> Iterator[Dialogue]:
    h1, h2 = rng.sample(["0", "4"], 2)

    def holder(h: str) -> str:
        if style == "expert":
            return f"holder {h}"
        return rng.choice([f"the fuse holder with marker {h}", f"holder {h}", f"the holder with marker {h}"])

    fuse = rng.choice(["the dummy fuse", "the fuse"])
    put = f"Put {fuse} in {holder(h1)}."
    for fb in [f"No, into {holder(h2)}.", "Use the other holder.", f"Sorry, I meant {holder(h2)}."]:
        yield Dialogue("correction", [put, fb], {"literals": [inside("2", h2)]}, set())
    for fb in ["yes", "looks good", "go ahead"]:
        yield Dialogue("approval", [put, fb], {"literals": [inside("2", h1)]}, {1})
    yield Dialogue("addition", [put, f"and open {holder(h2)} too"], {"literals": [inside("2", h1), opened(h2)]}, set())
    asked = f"Put {fuse} in the holder."
    for ans in [f"marker {h1}", f"holder {h1}", f"the one with marker {h1}"]:
        yield Dialogue("answer", [asked, ans], {"literals": [inside("2", h1)]}, set())
    for ans in [f"marker {h1}", "both"]:
        goal = [opened(h1)] if ans != "both" else [opened("0"), opened("4")]
        yield Dialogue("answer", ["Open the holder.", ans], {"literals": goal}, set())
    go = rng.choice(["go ahead", "ok", "do it"])
    yield Dialogue("follow_up", [f"Open {holder(h1)}.", go, "The other one too."], {"literals": [opened(h2)]}, {1})
    # the fuse cannot be taken out of a holder (the holder is in the gripper's way): the robot explains
    yield Dialogue("follow_up", [put, go, "Now give it to me."], QUESTION, {1})
    yield Dialogue("removal", [f"Open both holders and put {fuse} in {holder(h1)}.", f"don't open {holder(h2)}"],
                   {"literals": [inside("2", h1)]}, set())  # fmt: skip


def generate() -> list[dict[str, object]]:
    rng = random.Random(2027)
    pool: list[tuple[str, str, Dialogue]] = []
    for style in STYLES:
        for setting in ("simple", "complex"):
            pool += [(setting, style, d) for d in blocks_patterns(setting, rng, style)]
            pool += [(setting, style, d) for d in answer_patterns(setting, rng, style)]
        pool += [("fuse_rack", style, d) for d in fuse_patterns("fuse_rack", rng, style)]
    by_style: dict[str, dict[str, list[tuple[str, str, Dialogue]]]] = {}
    for item in pool:
        by_style.setdefault(item[1], {}).setdefault(item[2].kind, []).append(item)
    chosen: list[tuple[str, str, Dialogue]] = []
    seen: set[tuple[str, ...]] = set()
    for style in STYLES:
        kinds = by_style[style]
        for group in kinds.values():
            rng.shuffle(group)
        taken = 0
        while taken < PER_STYLE and any(kinds.values()):
            for kind in ROUND:
                if taken >= PER_STYLE or not kinds.get(kind):
                    continue
                setting, _, d = kinds[kind].pop()
                worded = [
                    t if i in d.raw or not t else styled(t, style, rng, first=i == 0) for i, t in enumerate(d.turns)
                ]
                if tuple(worded) in seen:
                    continue
                seen.add(tuple(worded))
                chosen.append((setting, style, Dialogue(d.kind, worded, d.goal, d.raw)))
                taken += 1
    out = []
    for n, (setting, style, d) in enumerate(chosen, 1):
        out.append({"id": f"D{n:04d}", "setting": setting, "style": style, "kind": d.kind,
                    "turns": d.turns, "goal": d.goal})  # fmt: skip
    return out


def main() -> None:
    folder = Path(sys.argv[1])
    rows = generate()
    rng = random.Random(27)
    rng.shuffle(rows)
    half = len(rows) // 2
    for split, part in (("dev", rows[:half]), ("test", rows[half:])):
        part.sort(key=lambda r: str(r["id"]))
        with (folder / f"dialogues_{split}.jsonl").open("w", encoding="utf-8") as f:
            for row in part:
                f.write(json.dumps(row) + "\n")
        print(split, len(part))


if __name__ == "__main__":
    main()
