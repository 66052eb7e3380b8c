"""One lexicon: the reader's word tables live in ``lexicon.json`` / ``lexicon.py``, and
every word the reader's rules compare against is a word the lexicon knows."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from leracs.planning.symbolic import lexicon

PACKAGE = Path(lexicon.__file__).parent
#: Modules that speak (replies, PDDL names) or plan rather than read instructions and feedback.
NOT_READERS = {"wording.py", "pddl.py", "planner.py", "__init__.py", "geometry.py"}
#: Tables of internal tags, not words: clause kinds, entity kinds, inflection endings.
TAGS = {"_ACTING", "_ITEM_KINDS", "_INFLECTIONS"}
READERS = sorted(p for p in PACKAGE.rglob("*.py") if p.name not in NOT_READERS)


def _module_tables(path: Path) -> list[str]:
    """Module-level names bound to a literal collection of two or more word strings."""
    out = []
    for node in ast.parse(path.read_text("utf-8")).body:
        if not isinstance(node, (ast.Assign, ast.AnnAssign)) or node.value is None:
            continue
        if not isinstance(node.value, (ast.Set, ast.Tuple, ast.List, ast.Dict, ast.SetComp, ast.ListComp)):
            continue
        words = [
            n
            for n in ast.walk(node.value)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and re.fullmatch(r"[a-z]+( [a-z]+)*", n.value)
        ]
        target = node.targets[0] if isinstance(node, ast.Assign) else node.target
        if len(words) >= 2 and isinstance(target, ast.Name) and target.id not in ("__all__", *TAGS):
            out.append(target.id)
    return out


@pytest.mark.parametrize("path", READERS, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_word_table_is_defined_in_a_reader_module(path: Path) -> None:
    assert _module_tables(path) == [], f"{path.name}: move these tables to lexicon.json"


def test_every_table_says_where_it_came_from_and_is_read() -> None:
    code = "".join(p.read_text("utf-8") for p in PACKAGE.rglob("*.py"))
    for key, table in lexicon.DATA.tables.items():
        assert table.source.strip(), key
        assert f'"{key}"' in code, f"{key} is in lexicon.json but no rule reads it"


def test_a_missing_or_mistyped_table_is_a_clear_error() -> None:
    with pytest.raises(lexicon.LexiconError, match=r"no words table 'nowhere\.X'"):
        lexicon.word_set("nowhere.X")
    with pytest.raises(lexicon.LexiconError, match="no mapping table"):
        lexicon.word_map("framing.HEDGES")


def test_the_words_table_holds_every_words_table_and_names_a_missing_one() -> None:
    keys = {key for key, table in lexicon.DATA.tables.items() if table.kind == "words"}
    assert set(lexicon.WORDS) == keys
    assert lexicon.WORDS["requests._MODALS"] == lexicon.word_set("requests._MODALS")
    with pytest.raises(lexicon.LexiconError, match=r"no words table 'requests\._NOWHERE'"):
        lexicon.WORDS["requests._NOWHERE"]


def test_edit_patterns_are_compiled_from_the_lexicon_with_their_flags() -> None:
    restate = lexicon.EDIT_PATTERNS["restate"].search("No. WHAT I WANT:\nsort the blocks")
    assert restate is not None and restate.group(1) == "sort the blocks"
    assert lexicon.EDIT_PATTERNS["agree"].match("yes, do it") is not None
    assert lexicon.EDIT_PATTERNS["agree"].match("YES, do it") is None  # sentences arrive lower case
    with pytest.raises(lexicon.LexiconError, match="no patterns table"):
        lexicon.pattern_map("framing.HEDGES")


def test_a_bad_pattern_in_the_lexicon_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    table = lexicon.DATA.tables["goal_edits.PATTERNS"].model_copy(update={"value": {"broken": "(unclosed"}})
    data = lexicon.DATA.model_copy(update={"tables": {**lexicon.DATA.tables, "goal_edits.PATTERNS": table}})
    monkeypatch.setattr(lexicon, "DATA", data)
    with pytest.raises(lexicon.LexiconError, match=r"'goal_edits\.PATTERNS' holds a bad pattern"):
        lexicon.pattern_map("goal_edits.PATTERNS")
