"""Writes the dev and test splits of the dialogue corpus (run once; the output is package data).

Each dialogue is a hand-written pattern of 2-4 user turns (an instruction, then answers,
corrections, additions, removals, confirmations, approvals in words or follow-ups after
the plan ran) over one setting's objects, worded in one style of the instruction corpus.
Names are drawn with ``random.Random(2027)``. The split is by pattern family (one
template of feedback or answer wording, :func:`variants`): dev draws from the first
templates of each group, test only from templates written for it (``group/tN``) after the
dialogue reader had been tuned on dev, so no test turn uses a wording template of dev;
styles and settings are the same in both. The fresh split is
written elsewhere.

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


PER_STYLE = 8  # per split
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
    family: str = ""  # the pattern family: one template of one group ("correction.destination/2")


Pattern = Callable[[str, random.Random, str], Iterator[Dialogue]]


def _pair(rng: random.Random, setting: str) -> tuple[Obj, Obj]:
    a, b = rng.sample(BLOCKS[setting], 2)
    return a, b


def _cases(rng: random.Random) -> tuple[Obj, Obj]:
    c1, c2 = rng.sample(CASES, 2)
    return c1, c2


def variants(group: str, dev: list[str], test: list[str]) -> Iterator[tuple[str, str]]:
    """The templates of one group, each with its family: ``group/n`` for the templates dev
    draws from, ``group/tn`` for those written for test only (after the reader was tuned on dev)."""
    yield from ((f"{group}/{n}", t) for n, t in enumerate(dev))
    yield from ((f"{group}/t{n}", t) for n, t in enumerate(test))


def blocks_patterns(setting: str, rng: random.Random, style: str) -> Iterator[Dialogue]:
    a, b = _pair(rng, setting)
    c1, c2 = _cases(rng)
    A, B, C1, C2 = (name(o, style, rng) for o in (a, b, c1, c2))
    put = f"Put {A} in {C1}." if style != "goal" else f"{A[0].upper() + A[1:]} should end up in {C1}."
    # corrections: destination, object
    for family, fb in variants(
        "correction.destination",
        [f"No, into {C2}.", f"no, {C2}", f"Wait, put it in {C2} instead.", "Use the other case.",
         f"Wrong one, I want it in {C2}.", f"Sorry, I meant {C2}.", f"Not {C1}, {C2}.", f"It should be in {C2}."],
        [f"Actually, {C2}.", f"Make that {C2}.", f"I'd rather have it in {C2}.", f"Put it into {C2}, not {C1}.",
         "The other case, please.", f"Hmm, no. {C2}."],
    ):  # fmt: skip
        yield Dialogue("correction", [put, fb], {"literals": [inside(a.id, c2.id)]}, set(), family)
    for family, fb in variants(
        "correction.object",
        [f"Sorry, I meant {B}.", f"No, {B}.", f"Not {A}, {B}.", f"Use {B} instead of {A}."],
        [f"Oops, {B}, not {A}.", f"I wanted {B}.", f"Take {B} instead.", f"No no, {B}."],
    ):  # fmt: skip
        yield Dialogue("correction", [put, fb], {"literals": [inside(b.id, c1.id)]}, set(), family)
    if a.kind == b.kind:
        for family, fb in variants("correction.other", [f"the other {a.kind}"], [f"No, the other {a.kind}."]):
            yield Dialogue("correction", [put, fb], {"literals": [inside(b.id, c1.id)]}, set(), family)
    # additions
    for family, fb in variants(
        "addition.inside",
        [f"And also {B} into {C2}.", f"Then {B} into {C2}.", f"Also put {B} in {C2}."],
        [f"Plus {B} in {C2}.", f"After that, put {B} into {C2}.", f"And {B} goes in {C2}."],
    ):  # fmt: skip
        yield Dialogue("addition", [put, fb], {"literals": [inside(a.id, c1.id), inside(b.id, c2.id)]}, set(), family)
    for family, fb in variants(
        "addition.hand",
        [f"Then hand me {B}.", f"And give me {B} after that.", f"Also pass me {B}."],
        [f"Afterwards give me {B}.", f"And then bring me {B}.", f"Hand {B} to me as well."],
    ):  # fmt: skip
        yield Dialogue("addition", [put, fb], {"literals": [inside(a.id, c1.id), hand(b.id)]}, set(), family)
    for family, fb in variants("addition.too", [f"{B} too."], [f"{B} as well."]):
        yield Dialogue("addition", [put, fb], {"literals": [inside(a.id, c1.id), inside(b.id, c1.id)]}, set(), family)
    # removals
    both = f"Put {A} in {C1} and {B} in {C2}."
    for family, fb in variants(
        "removal.object",
        [f"Leave {B} where it is.", "Only the first part.", f"Don't move {B}.", f"Skip {B}."],
        [f"Don't touch {B}.", f"Keep {B} where it is.", f"Forget about {B}.", "Just the first part."],
    ):  # fmt: skip
        yield Dialogue("removal", [both, fb], {"literals": [inside(a.id, c1.id)]}, set(), family)
    handed = f"Put {A} in {C1} and give me {B}."
    for family, fb in variants(
        "removal.hand",
        ["Skip the hand-over.", "Don't give me anything.", "Forget the hand-over."],
        ["No hand-over.", "Don't hand me anything.", "Leave out the hand-over."],
    ):  # fmt: skip
        yield Dialogue("removal", [handed, fb], {"literals": [inside(a.id, c1.id)]}, set(), family)
    for family, fb in variants("removal.put", [f"Don't put {A} in {C1}."], [f"Do not put {A} into {C1}."]):
        yield Dialogue("removal", [handed, fb], {"literals": [hand(b.id)]}, set(), family)
    # reorder (the same goal; the order is the robot's to change)
    for family, fb in variants(
        "reorder", [f"{b.colour} first", f"Do {B} first."], [f"Start with {B}.", f"{B} goes first."]
    ):
        yield Dialogue("reorder", [both, fb], {"literals": [inside(a.id, c1.id), inside(b.id, c2.id)]}, set(), family)
    # constraint on a choice
    any_block = "Give me a block." if setting == "simple" else "Give me one of the cubes."
    cubes = [o for o in BLOCKS[setting] if o.kind == "cube"]
    first, other = rng.sample(cubes, 2)
    for family, fb in variants(
        "constraint",
        [f"Not the {first.colour} one.", f"not {name(first, style, rng)}", f"Anything but the {first.colour} one."],
        [f"Any except the {first.colour} one.", f"Not that {first.colour} one.",
         f"Everything but {name(first, style, rng)}."],
    ):  # fmt: skip
        yield Dialogue("constraint", [any_block, fb], {"literals": [hand(other.id)]}, set(), family)
    # confirmations
    stack = "Stack the two cubes." if style != "expert" else "Stack cube 3 and cube 4."
    top, bottom = rng.sample(cubes, 2)
    for family, fb in variants(
        "confirmation.stack",
        [f"{top.colour} on top", f"{bottom.colour} at the bottom", f"The {top.colour} one goes on top."],
        [f"the {top.colour} cube on top", f"The {bottom.colour} one at the bottom."],
    ):  # fmt: skip
        yield Dialogue("confirmation", [stack, fb], {"literals": [on(top.id, bottom.id)]}, set(), family)
    for family, fb in variants(
        "confirmation.put",
        [f"Yes, {C1}.", f"Right, {A} goes in {C1}."],
        [f"Exactly, {C1}.", f"Correct, {A} into {C1}."],
    ):
        yield Dialogue("confirmation", [put, fb], {"literals": [inside(a.id, c1.id)]}, set(), family)
    # approvals in words
    for family, fb in variants(
        "approval",
        ["yes", "ok", "looks good", "go ahead", "do it", "Yes, do it.", "sounds good, go"],
        ["sure", "fine", "perfect, go", "ok, execute it", "great", "yes please", "that works"],
    ):  # fmt: skip
        yield Dialogue("approval", [put, fb], {"literals": [inside(a.id, c1.id)]}, {1}, family)
    for family, fb in variants("approval.after-correction", ["ok go ahead"], ["looks good now"]):
        yield Dialogue("approval", [put, f"no, {C2}", fb], {"literals": [inside(a.id, c2.id)]}, {2}, family)
    # new instructions
    for family, fb in variants(
        "new",
        [f"Forget that. Hand me {B}.", f"Start over: give me {B}.", f"Never mind, just give me {B}."],
        [f"Scratch that, give me {B}.", f"New task: hand me {B}."],
    ):  # fmt: skip
        yield Dialogue("new", [put, fb], {"literals": [hand(b.id)]}, set(), family)
    # follow-ups after the plan ran
    go = rng.choice(["go ahead", "ok", "yes", "do it"])
    for family, fb in variants(
        "follow_up.hand",
        ["Now give it to me.", "now hand it over", "Give it back to me."],
        ["Now pass it to me.", "Next, give it to me.", "Hand it to me now."],
    ):  # fmt: skip
        yield Dialogue("follow_up", [put, go, fb], {"literals": [hand(a.id)]}, {1}, family)
    for family, fb in variants(
        "follow_up.same",
        [f"Do the same with {B}.", f"Now {B} too.", f"Same for {B}."],
        [f"Now the same for {B}.", f"Likewise with {B}.", f"Same with {B}, please."],
    ):  # fmt: skip
        yield Dialogue("follow_up", [put, go, fb], {"literals": [inside(b.id, c1.id)]}, {1}, family)
    if a.kind == b.kind:
        for family, fb in variants("follow_up.other", ["And the other one too."], ["The other one as well."]):
            yield Dialogue("follow_up", [put, go, fb], {"literals": [inside(b.id, c1.id)]}, {1}, family)
    for family, fb in variants("follow_up.back", ["Put it back."], ["Move it back where it was."]):
        yield Dialogue("follow_up", [put, go, fb], QUESTION, {1}, family)


def answer_patterns(setting: str, rng: random.Random, style: str) -> Iterator[Dialogue]:
    cubes = [o for o in BLOCKS[setting] if o.kind == "cube"]
    x = rng.choice(cubes)
    c1, c2 = _cases(rng)
    asked = f"Put the cube in {name(c1, style, rng)}."
    for family, ans in variants(
        "answer.object",
        [f"the {x.colour} one", f"marker {x.id}", x.colour, f"I mean the {x.colour} cube", f"{name(x, style, rng)}"],
        [f"{x.colour} cube", f"the one with marker {x.id}", f"that {x.colour} one", f"it's the {x.colour} one"],
    ):  # fmt: skip
        yield Dialogue("answer", [asked, ans], {"literals": [inside(x.id, c1.id)]}, set(), family)
    for family, (first, then) in variants2(
        "answer.after-nothing",
        [("hmm", f"the {x.colour} one"), ("", f"marker {x.id}")],
        [("not sure", f"marker {x.id}"), ("", f"the {x.colour} cube")],
    ):  # fmt: skip
        yield Dialogue("answer", [asked, first, then], {"literals": [inside(x.id, c1.id)]}, {1}, family)
    where = f"Put {name(x, style, rng)} in the case."
    for family, ans in variants(
        "answer.destination",
        [f"the {c2.colour} one", f"into the {c2.colour} case", f"marker {c2.id}", f"in {name(c2, style, rng)}"],
        [c2.colour, f"the {c2.colour} box", f"put it in the {c2.colour} one", f"the one with marker {c2.id}"],
    ):  # fmt: skip
        yield Dialogue("answer", [where, ans], {"literals": [inside(x.id, c2.id)]}, set(), family)
    give = "Give me the block." if setting == "simple" else "Give me the cube."
    for family, ans in variants(
        "answer.hand", [f"the {x.colour} one", f"{x.colour}"], [f"the {x.colour} cube", f"marker {x.id}"]
    ):
        yield Dialogue("answer", [give, ans], {"literals": [hand(x.id)]}, set(), family)
    if setting == "complex":
        r = [o for o in BLOCKS[setting] if o.kind == "rectangle"]
        both = f"Put both long pieces into {name(c1, style, rng)}."
        for family, ans in variants(
            "answer.both",
            ["I mean the yellow rectangle and the green rectangle", "the yellow and the green rectangle",
             "the rectangles", "the two rectangles", "marker 5 and marker 0"],
            ["the green rectangle and the yellow rectangle", "both rectangles", "the yellow one and the green one"],
        ):  # fmt: skip
            yield Dialogue(
                "answer", [both, ans], {"literals": [inside(r[0].id, c1.id), inside(r[1].id, c1.id)]}, set(), family
            )
        y = rng.choice(r)
        one = f"Put the long piece in {name(c1, style, rng)}."
        for family, ans in variants(
            "answer.long",
            [f"the {y.colour} one", f"marker {y.id}", f"sorry, the {y.colour} rectangle"],
            [y.colour, f"the {y.colour} long piece", f"I mean the {y.colour} one"],
        ):  # fmt: skip
            yield Dialogue("answer", [one, ans], {"literals": [inside(y.id, c1.id)]}, set(), family)
        stack = "Put the rectangle on the cube."
        for family, (first, then) in variants2(
            "answer.two", [(f"the {y.colour} one", f"the {x.colour} one")], [(y.colour, x.colour)]
        ):
            yield Dialogue("answer", [stack, first, then], {"literals": [on(y.id, x.id)]}, set(), family)
        for family, ans in variants(
            "answer.markers", [f"marker {y.id} on marker {x.id}"], [f"put marker {y.id} on marker {x.id}"]
        ):
            yield Dialogue("answer", [stack, ans], {"literals": [on(y.id, x.id)]}, set(), family)


def variants2(
    group: str, dev: list[tuple[str, str]], test: list[tuple[str, str]]
) -> Iterator[tuple[str, tuple[str, str]]]:
    """:func:`variants` for templates of two turns."""
    yield from ((f"{group}/{n}", t) for n, t in enumerate(dev))
    yield from ((f"{group}/t{n}", t) for n, t in enumerate(test))


def fuse_patterns(setting: str, rng: random.Random, style: str) -> Iterator[Dialogue]:
    h1, h2 = rng.sample(["0", "4"], 2)

    def holder(h: str) -> str:
        if style == "expert":
            return f"holder {h}"
        return rng.choice([f"the fuse holder with marker {h}", f"holder {h}", f"the holder with marker {h}"])

    fuse = rng.choice(["the dummy fuse", "the fuse"])
    put = f"Put {fuse} in {holder(h1)}."
    for family, fb in variants(
        "fuse.correction",
        [f"No, into {holder(h2)}.", "Use the other holder.", f"Sorry, I meant {holder(h2)}."],
        [f"Actually, {holder(h2)}.", "The other holder, please.", f"Wrong holder, use {holder(h2)}."],
    ):  # fmt: skip
        yield Dialogue("correction", [put, fb], {"literals": [inside("2", h2)]}, set(), family)
    for family, fb in variants("fuse.approval", ["yes", "looks good", "go ahead"], ["ok", "fine", "do it"]):
        yield Dialogue("approval", [put, fb], {"literals": [inside("2", h1)]}, {1}, family)
    for family, fb in variants("fuse.addition", [f"and open {holder(h2)} too"], [f"also open {holder(h2)}"]):
        yield Dialogue("addition", [put, fb], {"literals": [inside("2", h1), opened(h2)]}, set(), family)
    asked = f"Put {fuse} in the holder."
    for family, ans in variants(
        "fuse.answer",
        [f"marker {h1}", f"holder {h1}", f"the one with marker {h1}"],
        [f"the holder with marker {h1}", f"number {h1}"],
    ):  # fmt: skip
        yield Dialogue("answer", [asked, ans], {"literals": [inside("2", h1)]}, set(), family)
    for family, ans in variants("fuse.open", [f"marker {h1}", "both"], [f"holder {h1}", "both of them"]):
        goal = [opened("0"), opened("4")] if ans.startswith("both") else [opened(h1)]
        yield Dialogue("answer", ["Open the holder.", ans], {"literals": goal}, set(), family)
    go = rng.choice(["go ahead", "ok", "do it"])
    for family, fb in variants("fuse.other", ["The other one too."], ["Now the other holder."]):
        yield Dialogue("follow_up", [f"Open {holder(h1)}.", go, fb], {"literals": [opened(h2)]}, {1}, family)
    # the fuse cannot be taken out of a holder (the holder is in the gripper's way): the robot explains
    for family, fb in variants("fuse.hand", ["Now give it to me."], ["Now hand me the fuse."]):
        yield Dialogue("follow_up", [put, go, fb], QUESTION, {1}, family)
    for family, fb in variants("fuse.removal", [f"don't open {holder(h2)}"], [f"leave {holder(h2)} closed"]):
        yield Dialogue("removal", [f"Open both holders and put {fuse} in {holder(h1)}.", fb],
                       {"literals": [inside("2", h1)]}, set(), family)  # fmt: skip


def pool() -> list[tuple[str, str, Dialogue]]:
    """Every pattern, for every style and setting, with names drawn by ``random.Random(2027)``."""
    rng = random.Random(2027)
    out: list[tuple[str, str, Dialogue]] = []
    for style in STYLES:
        for setting in ("simple", "complex"):
            out += [(setting, style, d) for d in blocks_patterns(setting, rng, style)]
            out += [(setting, style, d) for d in answer_patterns(setting, rng, style)]
        out += [("fuse_rack", style, d) for d in fuse_patterns("fuse_rack", rng, style)]
    return out


def split_of(family: str) -> str:
    """The split of a pattern family: ``test`` for the templates written for test only."""
    return "test" if "/t" in family else "dev"


def choose(
    items: list[tuple[str, str, Dialogue]], rng: random.Random, per_style: int
) -> list[tuple[str, str, Dialogue]]:
    """*per_style* dialogues of each style, the kinds in turn (:data:`ROUND`), worded in the style."""
    by_style: dict[str, dict[str, list[tuple[str, str, Dialogue]]]] = {}
    for item in items:
        by_style.setdefault(item[1], {}).setdefault(item[2].kind, []).append(item)
    chosen: list[tuple[str, str, Dialogue]] = []
    seen: set[tuple[str, ...]] = set()
    cursor = 0
    for style in STYLES:
        kinds = by_style[style]
        for group in kinds.values():
            rng.shuffle(group)
        taken = 0
        while taken < per_style and any(kinds.values()):
            kind = ROUND[cursor % len(ROUND)]  # the kinds in turn, on from where the last style stopped
            cursor += 1
            if kinds.get(kind):
                setting, _, d = kinds[kind].pop()
                worded = [
                    t if i in d.raw or not t else styled(t, style, rng, first=i == 0) for i, t in enumerate(d.turns)
                ]
                if tuple(worded) not in seen:
                    seen.add(tuple(worded))
                    chosen.append((setting, style, Dialogue(d.kind, worded, d.goal, d.raw, d.family)))
                    taken += 1
    return chosen


def generate() -> dict[str, list[dict[str, object]]]:
    """The dev and test splits: the same styles and settings, disjoint pattern families."""
    items = pool()
    rng = random.Random(2027)
    out: dict[str, list[dict[str, object]]] = {}
    number = 0
    for split in ("dev", "test"):
        rows = []
        for setting, style, d in choose([i for i in items if split_of(i[2].family) == split], rng, PER_STYLE):
            number += 1
            rows.append({"id": f"D{number:04d}", "setting": setting, "style": style, "kind": d.kind,
                         "family": d.family, "turns": d.turns, "goal": d.goal})  # fmt: skip
        out[split] = rows
    return out


def main() -> None:
    folder = Path(sys.argv[1])
    for split, rows in generate().items():
        with (folder / f"dialogues_{split}.jsonl").open("w", encoding="utf-8") as f:
            for row in rows:
                f.write(json.dumps(row) + "\n")
        print(split, len(rows))


if __name__ == "__main__":
    main()
