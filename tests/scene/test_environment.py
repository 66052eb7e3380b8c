"""Environment codec: the thesis's own environments (fixtures/) and the error cases."""

from __future__ import annotations

from pathlib import Path

import pytest

from leracs.errors import LeracsError
from leracs.scene import jsonish
from leracs.scene.entities import Entity, EntityNameError, State, StateKind
from leracs.scene.environment import Environment, EnvironmentFormatError, table_environment

FIXTURES = Path(__file__).resolve().parent / "fixtures"
TABLE = "on_something(<table>)"
EX12_OBJECTS = [
    '<red_cube(marker_id:"1")>',
    '<blue_cube(marker_id:"3")>',
    '<red_case(marker_id:"2")>',
    '<blue_case(marker_id:"4")>',
]
EX3_OBJECTS = [
    '<red_cube(marker_id:"1")>',
    '<blue_cube(marker_id:"3")>',
    '<yellow_rectangle(marker_id:"5")>',
    '<green_rectangle(marker_id:"6")>',
    '<red_case(marker_id:"2")>',
    '<blue_case(marker_id:"4")>',
]
FIG17_OBJECTS = [
    '<green_rectangle(marker_id:"0")>',
    '<red_cube(marker_id:"3")>',
    '<red_case(marker_id:"2")>',
    '<blue_case(marker_id:"1")>',
    '<blue_cube(marker_id:"4")>',
    '<yellow_rectangle(marker_id:"5")>',
]
APP9_OBJECTS = [
    '<fuse_holder(marker_id:"0")>',
    '<fuse_holder(marker_id:"4")>',
    "<fuse_rail>",
    "<bus_bars>",
    '<dummy_fuse(marker_id:"2")>',
]

#: fixture -> (objects in order, marker ids, object states)
EXPECTED: dict[str, tuple[list[str], list[str], dict[str, str]]] = {
    "app6_1_3_example1_input.txt": (
        EX12_OBJECTS,
        ["1", "2", "3", "4"],
        dict.fromkeys(EX12_OBJECTS, TABLE),
    ),
    "app6_1_3_example2_input.txt": (
        EX12_OBJECTS,
        ["1", "2", "3", "4"],
        dict.fromkeys(EX12_OBJECTS, TABLE),
    ),
    "app6_1_3_example3_input.txt": (
        EX3_OBJECTS,
        ["1", "2", "3", "4", "5", "6"],
        dict.fromkeys(EX3_OBJECTS, TABLE),
    ),
    "fig17_environment.txt": (
        FIG17_OBJECTS,
        ["0", "1", "2", "3", "4", "5"],
        dict.fromkeys(FIG17_OBJECTS, TABLE),
    ),
    "app9_environment.txt": (
        APP9_OBJECTS,
        ["0", "2", "4"],
        {
            # the duplicate key: closed() then open(), the second wins; holder 4 has none
            '<fuse_holder(marker_id:"0")>': "open()",
            "<fuse_rail>": TABLE,
            "<bus_bars>": "on_something(<fuse_rail>)",
            '<dummy_fuse(marker_id:"2")>': "on_something(<fuse_rail>)",
        },
    ),
}


def read(name: str) -> str:
    return (FIXTURES / name).read_text(encoding="utf-8")


def one_line(exc: pytest.ExceptionInfo[BaseException]) -> str:
    message = str(exc.value)
    assert message and "\n" not in message, message
    return message


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_thesis_environment_loads_with_its_objects_and_states(name: str) -> None:
    objects, markers, states = EXPECTED[name]
    env = Environment.loads(read(name))
    assert [str(a) for a in env.assets] == ["<table>", "<floor>"]
    assert {k: str(v) for k, v in env.asset_states.items()} == {"<table>": "on_something(<floor>)"}
    assert [str(o) for o in env.objects] == objects
    assert env.marker_ids() == markers
    assert {k: str(v) for k, v in env.object_states.items()} == states


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_thesis_environment_round_trips_and_dumps_stably(name: str) -> None:
    env = Environment.loads(read(name))
    text = env.dumps()
    again = Environment.loads(text)
    assert again == env
    assert again.dumps() == text
    assert Environment.loads(env.dumps(indent=None)) == env


def test_app9_duplicate_key_is_reported_and_the_second_value_wins() -> None:
    report = jsonish.ParseReport()
    data = jsonish.loads(read("app9_environment.txt"), report)
    assert report.duplicate_keys == ["<fuse_holder(marker_id:0)>"]
    assert data["object_states"]["<fuse_holder(marker_id:0)>"] == "open()"
    env = Environment.loads(read("app9_environment.txt"))
    assert env.state_of('<fuse_holder(marker_id:"4")>') is None
    assert env.state_of("fuse_holder(marker_id:0)") == State(kind=StateKind.OPEN)


def test_fig17_escaped_backticks_of_the_extracted_text_read_the_same() -> None:
    text = read("fig17_environment.txt")
    escaped = text.replace("`", "\\`")
    assert "\\`" in escaped
    assert Environment.loads(escaped) == Environment.loads(text)


def test_thesis_inputs_with_doubly_escaped_quotes_read_the_same() -> None:
    """The PDF shows the prompt's Python source (\\\\"1\\\\"), one escape level more."""
    text = read("app6_1_3_example3_input.txt")
    doubled = text.replace('\\"', '\\\\"')
    assert doubled != text
    assert Environment.loads(doubled) == Environment.loads(text)


def test_thesis_input_without_its_closing_brace_is_refused_as_truncated() -> None:
    text = read("app6_1_3_example1_input.txt").rstrip()
    assert text.endswith("}")
    with pytest.raises(LeracsError) as exc:
        Environment.loads(text[:-1])
    assert "truncated" in one_line(exc)


def test_app6_1_2_example_names_entities_it_does_not_list() -> None:
    """The prompt example gives states to red_cube 1 and blue_cube 3 but lists red_cube 0."""
    with pytest.raises(EnvironmentFormatError) as exc:
        Environment.loads(read("app6_1_2_environment.txt"))
    message = one_line(exc)
    assert '<red_cube(marker_id:"1")>' in message
    assert "not listed" in message
    assert '<red_cube(marker_id:"0")>' in message  # the listed names are given


def test_app6_2_2_environment_as_printed_is_refused_with_one_line() -> None:
    with pytest.raises(LeracsError) as exc:
        Environment.loads(read("app6_2_2_environment.txt"))
    assert "not closed" in one_line(exc)


def test_app6_2_2_environment_reads_once_its_list_is_closed() -> None:
    """The only damage is the missing ']' and the '}' inside the last string."""
    text = read("app6_2_2_environment.txt")
    fixed = text.replace('")>",\n\n"object_states"', '")>"],\n\n"object_states"')
    assert fixed != text
    fixed = fixed.replace('(<table>)}"\n}', '(<table>)"\n}}')
    assert fixed.count("}}") == 1
    env = Environment.loads(fixed)
    assert env.marker_ids() == ["0", "1", "2", "3", "4", "5"]
    assert env.state_of('<blue_cube(marker_id:"4")>') == State.on(Entity(name="table"))


# ---- error cases ------------------------------------------------------------------
VALID = (
    '{"assets": ["<table>"], "asset_states": {}, "objects": ["<red_cube(marker_id:\\"3\\")>"], '
    '"object_states": {"<red_cube(marker_id:\\"3\\")>": "STATE"}}'
)


def test_unknown_state_is_refused_naming_the_allowed_ones() -> None:
    with pytest.raises(EntityNameError) as exc:
        Environment.loads(VALID.replace("STATE", "crushed()"))
    message = one_line(exc)
    assert "crushed()" in message
    for allowed in ("on_something()", "inside_something()", "inside_hand()", "open()", "closed()"):
        assert allowed in message


def test_state_of_an_entity_not_listed_is_refused() -> None:
    text = VALID.replace("STATE", "on_something(<table>)").replace(
        '"object_states": {', '"object_states": {"<blue_cube>": "inside_hand()", '
    )
    with pytest.raises(EnvironmentFormatError) as exc:
        Environment.loads(text)
    assert "<blue_cube>" in one_line(exc)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("I see a red cube on the table.", "no JSON object"),
        ('{"assets": ["<table>"], "asset_states": {', "truncated"),
        ('{"assets": ["<table>"]}', "asset_states"),
        ('{"assets": 3, "asset_states": {}, "objects": [], "object_states": {}}', "assets"),
        (
            '{"assets": [], "asset_states": {}, "objects": [], "object_states": ["x"]}',
            "state entry",
        ),
        ('{"assets": [], "asset_states": {}, "objects": [], "object_states": 5}', "dictionary"),
        (
            '{"assets": ["<1table>"], "asset_states": {}, "objects": [], "object_states": {}}',
            "entity",
        ),
    ],
)
def test_unreadable_environments_give_one_line_errors(text: str, fragment: str) -> None:
    with pytest.raises(LeracsError) as exc:
        Environment.loads(text)
    assert fragment in one_line(exc)


def test_states_as_a_list_of_one_key_dicts_and_a_wrapper_are_read() -> None:
    """App. 6.1.2's format template: states as [{entity: state}], inside {"environment": ...}."""
    text = (
        '{"environment": {"assets": ["<table>", "<floor>"], '
        '"asset_states": [{"<table>": "on_something(<floor>)"}], '
        '"objects": ["<red_cube(marker_id:3)>", "<red_case(marker_id:2)>"], '
        '"object_states": [{"<red_cube(marker_id:3)>": '
        '"inside_something(<red_case(marker_id:2)>)"}, '
        '{"<red_case(marker_id:2)>": "on_something(<table>)"}]}}'
    )
    env = Environment.loads(text)
    assert env.object_states['<red_cube(marker_id:"3")>'] == State.inside(
        Entity(name="red_case", marker_id="2")
    )
    assert env.state_of("<table>") == State.on(Entity(name="floor"))


# ---- queries ----------------------------------------------------------------------
def test_queries_on_a_thesis_environment() -> None:
    env = Environment.loads(read("fig17_environment.txt"))
    assert env.by_marker(3) == Entity(name="red_cube", marker_id="3")
    assert env.by_marker("9") is None
    assert env.held() is None
    cube = Entity(name="red_cube", marker_id="3")
    holding = env.with_states({cube: State.held()})
    assert holding.held() == cube
    assert env.held() is None  # with_states copies
    assert holding.differences(env) == [f"{cube}: expected inside_hand(), observed {TABLE}"]


def test_on_a_case_counts_as_inside_it_unless_asked_otherwise() -> None:
    cube = Entity(name="red_cube", marker_id="3")
    case = Entity(name="red_case", marker_id="2")
    env = table_environment([cube, case])
    on_case, in_case = (
        env.with_states({cube: State.on(case)}),
        env.with_states({cube: State.inside(case)}),
    )
    assert on_case.same_as(in_case)
    assert not on_case.same_as(in_case, case_on_equals_inside=False)
    assert not on_case.same_as(env)


def test_differences_name_missing_and_unexpected_objects() -> None:
    cube, case = Entity(name="red_cube", marker_id="3"), Entity(name="red_case", marker_id="2")
    expected, observed = (
        table_environment([cube, case]),
        table_environment([case, Entity(name="blue_cube")]),
    )
    assert expected.differences(observed) == [f"{cube} is missing", "<blue_cube> is not expected"]


def test_canonical_sorts_objects_and_keeps_their_states() -> None:
    env = Environment.loads(read("fig17_environment.txt"))
    canonical = env.canonical()
    assert [str(o) for o in canonical.objects] == sorted(str(o) for o in env.objects)
    assert canonical.same_as(env)
    assert canonical.object_states == dict(sorted(env.object_states.items()))


def test_table_environment_puts_objects_on_the_table_by_default() -> None:
    cube = Entity(name="blue_cube", marker_id="4")
    env = table_environment([cube])
    assert env.to_thesis_dict() == {
        "assets": ["<table>", "<floor>"],
        "asset_states": {"<table>": "on_something(<floor>)"},
        "objects": ['<blue_cube(marker_id:"4")>'],
        "object_states": {'<blue_cube(marker_id:"4")>': TABLE},
    }
