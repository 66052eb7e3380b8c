"""The dialogue corpus: every split loads, ids are unique across splits, goals name the table's markers."""

from __future__ import annotations

import pytest

from leracs.errors import UsageError
from leracs.planning.corpus.dialogues import DIALOGUE_SPLITS, KINDS, load_dialogues, read_dialogues
from leracs.planning.corpus.judge import scene_of


def test_every_split_loads_with_unique_ids_and_known_kinds_and_settings() -> None:
    seen: dict[str, str] = {}
    for split in DIALOGUE_SPLITS:
        lines = load_dialogues(split)
        assert len(lines) >= 100, split
        for line in lines:
            assert line.id not in seen, f"{line.id} is in {seen.get(line.id)} and {split}"
            seen[line.id] = split
            assert line.kind in KINDS
            assert line.turns[0].strip(), f"{line.id}: the first turn is the instruction"


@pytest.mark.parametrize("split", DIALOGUE_SPLITS)
def test_goals_name_only_markers_on_their_table(split: str) -> None:
    tables = {s: set(scene_of(s)[1]) for s in ("simple", "complex", "fuse_rack")}
    for line in load_dialogues(split):
        assert set(line.goal.marker_ids()) <= tables[line.setting], line.id


def test_an_unknown_split_and_a_bad_line_are_refused_with_what_is_allowed() -> None:
    with pytest.raises(UsageError, match="fresh2"):
        load_dialogues("train")
    with pytest.raises(Exception, match="line 1"):
        read_dialogues('{"id": "x", "setting": "simple"}', "bad.jsonl")
