"""The tolerant JSON reader: what people and models actually write."""

from __future__ import annotations

import json
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from leracs.errors import LeracsError
from leracs.scene import jsonish
from leracs.scene.jsonish import JsonishError, ParseReport

PLAIN = {"a": [1, 2], "b": {"c": "d"}}


@pytest.mark.parametrize(
    "text",
    [
        '```json\n{"a": [1, 2], "b": {"c": "d"}}\n```',
        '```\n{"a": [1, 2], "b": {"c": "d"}}\n```',
        '```python\n{"a": [1, 2], "b": {"c": "d"}}```',
        'Here is the result:\n```json\n{"a": [1, 2], "b": {"c": "d"}}\n```\nLet me know!',
        'Sure. {"a": [1, 2], "b": {"c": "d"}} Anything else?',
        'environment = {"a": [1, 2], "b": {"c": "d"}}',
        'environment: {"a": [1, 2], "b": {"c": "d"}}',
        '"{"a": [1, 2], "b": {"c": "d"}}"',  # the thesis's '"' delimiters
        '\'\'\'\n{"a": [1, 2], "b": {"c": "d"}}\n\'\'\'',
        '```\nprint("no object here")\n```\n{"a": [1, 2], "b": {"c": "d"}}',
    ],
)
def test_fences_labels_and_prose_around_the_object(text: str) -> None:
    assert jsonish.loads(text) == PLAIN


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("{'a': 'b', 'c': ['d', 'e']}", {"a": "b", "c": ["d", "e"]}),
        ("{'say': \"it's fine\"}", {"say": "it's fine"}),
        ("{'say': 'it\\'s fine'}", {"say": "it's fine"}),
        ('{"a": [1, 2,], "b": {"c": 1,},}', {"a": [1, 2], "b": {"c": 1}}),
        ("{'t': True, 'f': False, 'n': None}", {"t": True, "f": False, "n": None}),
        ('{"t": true, "f": false, "n": null}', {"t": True, "f": False, "n": None}),
        ("{a: 1, b_c: -2.5e1}", {"a": 1, "b_c": -25.0}),
        ('{"u": "\\u00e9\\n"}', {"u": "é\n"}),
        ('{"s": "line\nbreak"}', {"s": "line\nbreak"}),
        ('{"a": "}", "b": "{"}', {"a": "}", "b": "{"}),
        ('{"a": 1} {"b": 2}', {"a": 1}),
    ],
)
def test_relaxed_json(text: str, value: Any) -> None:
    assert jsonish.loads(text) == value


def test_repairs_are_reported_and_strict_json_needs_none() -> None:
    report = ParseReport()
    jsonish.loads('{"a": 1}', report)
    assert report.repairs == [] and report.duplicate_keys == []
    jsonish.loads("{'a': 1,}", report)
    assert len(report.repairs) == 1


@pytest.mark.parametrize(
    "text", ['{"a": 1, "b": {"c": 2}, "a": 3}', "{'a': 1, 'b': {'c': 2}, 'a': 3,}"]
)
def test_duplicate_keys_last_wins_and_are_reported(text: str) -> None:
    report = ParseReport()
    assert jsonish.loads(text, report) == {"a": 3, "b": {"c": 2}}
    assert report.duplicate_keys == ["a"]


@pytest.mark.parametrize(
    "text",
    [
        "Here's what I'd do: {'a': 'b'}. Don't worry, it's safe.",
        'The robot\'s plan: {"say": "the cube\'s on the table"} -- that\'s all',
        "I can't see it {'a': 'b'} isn't it",
    ],
)
def test_apostrophes_in_prose_are_not_quotes(text: str) -> None:
    data = jsonish.loads(text)
    assert data in ({"a": "b"}, {"say": "the cube's on the table"})


def test_doubly_escaped_quotes_are_unescaped_once() -> None:
    report = ParseReport()
    data = jsonish.loads('{"o": ["<red_cube(marker_id:\\\\"1\\\\")>"]}', report)
    assert data == {"o": ['<red_cube(marker_id:"1")>']}
    assert any("doubly escaped" in r for r in report.repairs)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("", "no JSON object"),
        ("I cannot do that.", "no JSON object"),
        ('["a", "b"]', "no JSON object"),
        ('{"a": [1, 2', "truncated"),
        ('```json\n{"task": {"steps": ["pick(\\"3\\")", "pla', "truncated"),
        ('{"a": "never closed}', "truncated"),
        ('{"a": 1 "b": 2}', "expected ',' or '}'"),
        ('{"a" 1}', "expected ':'"),
        ('{"a": [1 2]}', "expected ',' or ']'"),
        ('{"a": }', "expected a value"),
    ],
)
def test_unreadable_text_gives_one_line_errors(text: str, fragment: str) -> None:
    with pytest.raises(JsonishError) as exc:
        jsonish.loads(text)
    assert isinstance(exc.value, LeracsError)
    message = str(exc.value)
    assert fragment in message and "\n" not in message


def test_error_names_the_line() -> None:
    with pytest.raises(JsonishError) as exc:
        jsonish.loads('{\n"a": 1,\n"b" 2\n}')
    assert "line 3" in str(exc.value)


def test_extract_object_text_returns_the_first_balanced_block() -> None:
    assert jsonish.extract_object_text('x = {"a": {"b": "}"}} tail') == '{"a": {"b": "}"}}'


# Printable text only: repr() writes other characters as \x / \U escapes, which models do not.
_text = st.text(alphabet=st.characters(blacklist_characters="\\"), max_size=12).filter(
    str.isprintable
)
_scalars = st.none() | st.booleans() | st.integers(-(10**6), 10**6) | _text
_values = st.recursive(
    _scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_text, inner, max_size=4),
    max_leaves=12,
)
_objects = st.dictionaries(_text, _values, max_size=5)


@settings(max_examples=80, deadline=None)
@given(_objects)
def test_strict_json_and_python_reprs_read_back(value: dict[str, Any]) -> None:
    assert jsonish.loads(json.dumps(value)) == value
    assert (
        jsonish.loads(f"Here you go:\n```json\n{json.dumps(value, indent=2)}\n```\nDone.") == value
    )
    assert jsonish.loads(repr(value)) == value
