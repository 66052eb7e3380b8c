"""TaskPlan: the thesis's output dictionaries, the tolerant parser and the JSON schema."""

from __future__ import annotations

import json
import re
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from leracs.errors import LeracsError
from leracs.planning import (
    PlanParseError,
    TaskCohesion,
    TaskPlan,
    parse_task_plan,
    plan_from_dict,
    task_plan_json_schema,
    task_plan_response_format,
    write_schemas,
)
from leracs.planning.chat.base import grammar_safe_schema, pattern_is_grammar_safe
from leracs.planning.plan import ENTITY_PATTERN, REGENERATE_COMMAND, SCHEMAS, schema_text
from leracs.scene import jsonish
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment

HERE = Path(__file__).resolve().parent
THESIS = HERE.parent / "scene" / "fixtures"
REPLIES = HERE / "fixtures"


def thesis(name: str) -> str:
    return (THESIS / name).read_text(encoding="utf-8")


def reply(name: str) -> str:
    return (REPLIES / name).read_text(encoding="utf-8")


def one_line_error(text: str) -> str:
    with pytest.raises(PlanParseError) as exc:
        parse_task_plan(text)
    assert isinstance(exc.value, LeracsError)
    message = str(exc.value)
    assert message and "\n" not in message, message
    return message


def entity(name: str, marker: str | None = None) -> Entity:
    return Entity(name=name, marker_id=marker)


RED_CUBE, BLUE_CUBE = entity("red_cube", "1"), entity("blue_cube", "3")
RED_CASE, BLUE_CASE = entity("red_case", "2"), entity("blue_case", "4")
EX12_OBJECTS = [str(e) for e in (RED_CUBE, BLUE_CUBE, RED_CASE, BLUE_CASE)]

#: thesis output -> (input environment fixture, length, summary, object_name, changed states)
THESIS_PLANS: dict[str, tuple[str, int, str, list[str], dict[str, State]]] = {
    "app6_1_3_example1_output.txt": (
        "app6_1_3_example1_input.txt",
        8,
        "put the cube in the case of the same color",
        EX12_OBJECTS,
        {str(RED_CUBE): State.on(RED_CASE)},
    ),
    "app6_1_3_example2_output.txt": (
        "app6_1_3_example2_input.txt",
        6,
        "push the cube twice to the right",
        EX12_OBJECTS,
        {str(RED_CUBE): State.held()},  # the thesis's own slip, kept
    ),
    "app6_1_3_example3_output.txt": (
        "app6_1_3_example3_input.txt",
        13,
        "Sort a rectangle in a case and a cube in the other case",
        [
            str(RED_CUBE),
            str(BLUE_CUBE),
            '<yellow_rectangle(marker_id:"5")>',
            '<green_rectangle(marker_id:"6")>',
            str(RED_CASE),
            str(BLUE_CASE),
        ],
        {
            str(RED_CUBE): State.on(BLUE_CASE),
            '<yellow_rectangle(marker_id:"5")>': State.on(RED_CASE),
        },
    ),
    "fig17_plan.txt": (
        "fig17_environment.txt",
        13,
        "Build two towers from the blocks",
        [
            '<green_rectangle(marker_id:"0")>',
            '<red_cube(marker_id:"3")>',
            '<red_case(marker_id:"2")>',
            '<blue_case(marker_id:"1")>',
            '<blue_cube(marker_id:"4")>',
            '<yellow_rectangle(marker_id:"5")>',
        ],
        {
            '<red_cube(marker_id:"3")>': State.on(entity("yellow_rectangle", "5")),
            '<blue_cube(marker_id:"4")>': State.on(entity("green_rectangle", "0")),
        },
    ),
}


# ---- the thesis's output dictionaries ---------------------------------------------
@pytest.mark.parametrize("name", sorted(THESIS_PLANS))
def test_thesis_output_dicts_parse_into_plans(name: str) -> None:
    input_name, length, summary, object_name, changed = THESIS_PLANS[name]
    plan = parse_task_plan(thesis(name))
    cohesion = plan.task_cohesion
    assert len(cohesion.task_sequence) == len(cohesion.step_instructions) == length
    assert cohesion.task_sequence[:2] == ["all_update()", "init_constraints()"]
    assert cohesion.task_sequence[-1] == "move_camera_state_low()"
    assert plan.instruction_summary == summary
    assert plan.question == "" and not plan.asks_user
    assert cohesion.object_name == object_name
    before = Environment.loads(thesis(input_name))
    assert plan.environment_before == before
    expected_after = {**before.object_states, **changed}
    assert plan.environment_after.object_states == expected_after
    assert plan.environment_after.objects == before.objects


def test_task_sequence_strings_are_kept_as_the_model_wrote_them() -> None:
    ex2 = parse_task_plan(thesis("app6_1_3_example2_output.txt")).task_cohesion.task_sequence
    assert ex2[2] == 'self.move_to_marker("1")'
    assert ex2[4] == 'push("1", ["right", "right"])'
    ex1 = parse_task_plan(thesis("app6_1_3_example1_output.txt")).task_cohesion.task_sequence
    assert ex1[4] == 'pick("0")'  # the thesis's slip: it moved to marker 1
    fig17 = parse_task_plan(thesis("fig17_plan.txt"))
    assert fig17.task_cohesion.task_sequence[4] == "pick(`3`)"
    assert fig17.steps[4] == (
        "pick(`3`)",
        "pick the red cube by grasping with the end-effector.",
    )


def test_fig17_environment_before_is_the_environment_the_chat_showed() -> None:
    plan = parse_task_plan(thesis("fig17_plan.txt"))
    assert plan.environment_before == Environment.loads(thesis("fig17_environment.txt"))


def test_misplaced_keys_are_moved_into_place() -> None:
    """Example 2: object_name at the top; Fig. 17: summary and question in task_cohesion."""
    ex2 = jsonish.loads(thesis("app6_1_3_example2_output.txt"))
    assert "object_name" in ex2 and "object_name" not in ex2["task_cohesion"]
    assert parse_task_plan(thesis("app6_1_3_example2_output.txt")).task_cohesion.object_name
    fig17 = jsonish.loads(thesis("fig17_plan.txt"))
    assert "instruction_summary" in fig17["task_cohesion"] and "instruction_summary" not in fig17
    plan = parse_task_plan(thesis("fig17_plan.txt"))
    assert plan.to_thesis_dict()["instruction_summary"] == "Build two towers from the blocks"
    assert set(plan.to_thesis_dict()["task_cohesion"]) == {
        "task_sequence",
        "step_instructions",
        "object_name",
    }


@pytest.mark.parametrize("name", sorted(THESIS_PLANS))
def test_plans_round_trip_through_the_thesis_dict(name: str) -> None:
    plan = parse_task_plan(thesis(name))
    text = plan.dumps()
    assert list(json.loads(text)) == [
        "task_cohesion",
        "environment_before",
        "environment_after",
        "instruction_summary",
        "question",
    ]
    assert json.loads(text) == plan.to_thesis_dict()
    again = parse_task_plan(text)
    assert again == plan
    assert again.dumps() == text
    assert TaskPlan.loads(plan.dumps(indent=None)) == plan
    assert plan_from_dict(plan.to_thesis_dict()) == plan


def test_the_pdf_spellings_read_the_same() -> None:
    """The PDF shows \\\\" (the prompt's Python source) and \\` (the converter's escape)."""
    ex3 = thesis("app6_1_3_example3_output.txt")
    assert parse_task_plan(ex3.replace('\\"', '\\\\"')) == parse_task_plan(ex3)
    fig17 = thesis("fig17_plan.txt")
    assert parse_task_plan(fig17.replace("`", "\\`")) == parse_task_plan(fig17)


def test_duplicates_and_repairs_are_reported() -> None:
    report = jsonish.ParseReport()
    parse_task_plan(thesis("app6_1_3_example3_output.txt"), report)
    assert report.repairs  # the trailing commas
    text = thesis("app6_1_3_example1_output.txt").replace(
        '"question": ""', '"question": "", "question": ""'
    )
    report = jsonish.ParseReport()
    parse_task_plan(text, report)
    assert report.duplicate_keys == ["question"]


def test_app9_partial_plan_is_refused_naming_what_is_missing() -> None:
    """Decision: only question ("") and object_name ([]) get defaults; App. 9 lacks more."""
    message = one_line_error(thesis("app9_task_decomposition.txt"))
    for key in (
        "environment_before",
        "environment_after",
        "instruction_summary",
        "task_cohesion.step_instructions",
    ):
        assert key in message
    assert "object_name" not in message.split(";")[0]


def test_app9_as_printed_with_its_lost_quote_is_refused() -> None:
    text = thesis("app9_task_decomposition.txt").replace(
        '"move_camera_state_low()"', '"move_camera_state_low()'
    )
    assert "not closed" in one_line_error(text)  # the open string swallows the brackets


def test_app6_2_2_plan_as_printed_is_refused_as_not_closed() -> None:
    message = one_line_error(thesis("app6_2_2_plan.txt"))
    assert "not closed" in message and "truncated" in message


# ---- what models really send -------------------------------------------------------
def test_python_style_reply_in_a_fence_with_prose() -> None:
    plan = parse_task_plan(reply("python_style.txt"))
    assert plan.task_cohesion.task_sequence[2] == "move_to_marker('4')"
    assert plan.question == ""  # None
    assert plan.task_cohesion.object_name == [
        '<blue_cube(marker_id:"4")>',
        '<blue_case(marker_id:"1")>',
    ]
    assert plan.environment_after.state_of("<blue_cube(marker_id:4)>") == State.inside(
        entity("blue_case", "1")
    )


@pytest.mark.parametrize(
    "wrap",
    [
        lambda t: f"```json\n{t}\n```",
        lambda t: f"Here is the plan you asked for:\n```\n{t}\n```\nI hope it's right.",
        lambda t: f'"{t}"',  # thesis rule 8: '"' at the beginning and the end
        lambda t: f"'''\n{t}\n'''",
        lambda t: f"dictionary = {t}",
        lambda t: json.dumps(t),  # the whole reply sent as one JSON string
        lambda t: json.dumps({"dictionary": json.loads(t)}),
    ],
)
def test_wrapped_replies_parse(wrap: Any) -> None:
    plan = parse_task_plan(thesis("app6_1_3_example1_output.txt"))
    assert parse_task_plan(wrap(plan.dumps())) == plan


def test_a_flat_reply_without_task_cohesion_is_read() -> None:
    plan = parse_task_plan(thesis("app6_1_3_example1_output.txt"))
    flat = plan.to_thesis_dict()
    flat.update(flat.pop("task_cohesion"))
    assert plan_from_dict(flat) == plan


def test_optional_keys_get_their_defaults() -> None:
    data = parse_task_plan(thesis("app6_1_3_example1_output.txt")).to_thesis_dict()
    del data["question"]
    del data["task_cohesion"]["object_name"]
    plan = plan_from_dict(data)
    assert plan.question == ""
    assert plan.task_cohesion.object_name == []


def test_a_question_means_the_model_asks_the_user() -> None:
    data = parse_task_plan(thesis("app6_1_3_example1_output.txt")).to_thesis_dict()
    data["question"] = "Which cube do you mean?"
    assert plan_from_dict(data).asks_user


def test_environments_sent_as_text_or_state_pairs_are_read() -> None:
    plan = parse_task_plan(thesis("app6_1_3_example3_output.txt"))
    data = plan.to_thesis_dict()
    data["environment_before"] = json.dumps(data["environment_before"])
    data["environment_after"] = to_pairs(data["environment_after"])
    assert plan_from_dict(data) == plan


@pytest.mark.parametrize(
    ("name", "fragments"),
    [
        ("truncated.txt", ["no task plan in the reply", "truncated"]),
        ("prose_only.txt", ["no task plan in the reply", "no JSON object"]),
        ("not_a_dict.txt", ["no JSON object"]),
        ("missing_keys.txt", ["missing keys environment_after, instruction_summary"]),
        ("length_mismatch.txt", ["task_sequence and step_instructions lengths differ: 8 vs 7"]),
        ("bad_environment.txt", ["bad environment_after", "unknown state crushed()"]),
    ],
)
def test_malformed_replies_give_one_line_errors(name: str, fragments: list[str]) -> None:
    message = one_line_error(reply(name))
    for fragment in fragments:
        assert fragment in message


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda d: d["task_cohesion"].update(task_sequence="all_update()"), "task_sequence"),
        (lambda d: d["task_cohesion"].update(step_instructions=[1, 2]), "step_instructions.0"),
        (lambda d: d.update(task_cohesion=["all_update()"]), "task_cohesion must be a dictionary"),
        (lambda d: d.update(environment_before=["<table>"]), "bad environment_before"),
        (lambda d: d["environment_before"].pop("objects"), "bad environment_before: objects"),
        (lambda d: d["task_cohesion"].update(object_name=["<7up>"]), "bad object_name"),
        (lambda d: d.update(instruction_summary=None), "instruction_summary"),
        (lambda d: d.pop("task_cohesion"), "missing key task_cohesion"),
    ],
)
def test_wrong_types_give_one_line_errors(change: Any, fragment: str) -> None:
    data = parse_task_plan(thesis("app6_1_3_example1_output.txt")).to_thesis_dict()
    change(data)
    with pytest.raises(PlanParseError) as exc:
        plan_from_dict(data)
    assert fragment in str(exc.value) and "\n" not in str(exc.value)


def test_reply_must_be_text() -> None:
    with pytest.raises(PlanParseError, match="must be text"):
        parse_task_plan(b"{}")  # type: ignore[arg-type,unused-ignore]


def test_cohesion_built_in_code_is_checked_too() -> None:
    with pytest.raises(PlanParseError, match="lengths differ: 2 vs 1"):
        TaskCohesion(task_sequence=["all_update()", "x()"], step_instructions=["a"], object_name=[])
    cohesion = TaskCohesion(
        task_sequence=[" all_update() "], step_instructions=["update."], object_name=["red cube"]
    )
    assert cohesion.task_sequence == ["all_update()"]
    assert cohesion.object_name == ["<red_cube>"]


_calls = st.lists(st.from_regex(r"[a-z_]{1,12}\(\"[0-9]\"\)", fullmatch=True), max_size=20)


@settings(max_examples=30, deadline=None)
@given(calls=_calls, summary=st.text(max_size=40), question=st.text(max_size=20))
def test_any_plan_round_trips(calls: list[str], summary: str, question: str) -> None:
    base = parse_task_plan(thesis("app6_1_3_example1_output.txt"))
    plan = TaskPlan(
        task_cohesion=TaskCohesion(
            task_sequence=calls, step_instructions=[f"step {i}" for i in calls], object_name=[]
        ),
        environment_before=base.environment_before,
        environment_after=base.environment_after,
        instruction_summary=summary.strip(),
        question=question,
    )
    assert parse_task_plan(plan.dumps()) == plan


# ---- JSON schema --------------------------------------------------------------------
ALLOWED_KEYWORDS = {
    "type",
    "properties",
    "required",
    "additionalProperties",
    "items",
    "description",
    "title",
    "pattern",
}


def schema_nodes(node: Any) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    if isinstance(node, dict):
        out.append(node)
        for key in ("items", "additionalProperties"):
            if isinstance(node.get(key), dict):
                out += schema_nodes(node[key])
        for child in node.get("properties", {}).values():
            out += schema_nodes(child)
    return out


def to_pairs(env: dict[str, Any]) -> dict[str, Any]:
    out = dict(env)
    for key in ("asset_states", "object_states"):
        out[key] = [{"entity": k, "state": v} for k, v in env[key].items()]
    return out


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_committed_schema_files_are_the_generated_ones(name: str) -> None:
    committed = resources.files("leracs.planning").joinpath("schemas", name).read_text("utf-8")
    assert committed == schema_text(name), (
        f"src/leracs/planning/schemas/{name} is out of date; regenerate it with: "
        f"{REGENERATE_COMMAND}"
    )


def test_write_schemas_writes_every_schema(tmp_path: Path) -> None:
    paths = write_schemas(tmp_path)
    assert sorted(p.name for p in paths) == sorted(SCHEMAS)
    for path in paths:
        assert path.read_text("utf-8") == schema_text(path.name)
    with pytest.raises(PlanParseError, match=r"known: task_plan\.schema\.json"):
        schema_text("plan.json")


@pytest.mark.parametrize("strict", [False, True])
def test_schema_is_closed_for_structured_output(strict: bool) -> None:
    schema = task_plan_json_schema(strict=strict)
    assert schema["type"] == "object"
    assert set(schema["properties"]) == {
        "task_cohesion",
        "environment_before",
        "environment_after",
        "instruction_summary",
        "question",
    }
    maps = 0
    for node in schema_nodes(schema):
        assert set(node) <= ALLOWED_KEYWORDS, set(node) - ALLOWED_KEYWORDS
        if node.get("type") != "object":
            continue
        if "properties" in node:
            assert node["additionalProperties"] is False
            assert node["required"] == list(node["properties"])
        else:  # entity -> state map, outside OpenAI's strict mode
            assert node["additionalProperties"]["type"] == "string"
            maps += 1
    assert maps == (0 if strict else 4)
    env = schema["properties"]["environment_before"]["properties"]
    assert env["assets"]["items"]["type"] == "string"
    assert env["objects"]["items"]["description"].startswith("an entity name")


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_schemas_hold_no_pattern_that_grammar_engines_break(name: str) -> None:
    """llama.cpp's json_schema_to_gbnf copies pattern characters into the grammar without
    JSON escaping: a pattern that matches a quote made every grammar-following reply
    invalid JSON (``"<red_cube(marker_id:"1")>"``). No committed schema may hold one."""
    committed = json.loads(resources.files("leracs.planning").joinpath("schemas", name).read_text("utf-8"))
    patterns = [node["pattern"] for node in all_nodes(committed) if isinstance(node.get("pattern"), str)]
    assert all(pattern_is_grammar_safe(p) for p in patterns), patterns
    assert grammar_safe_schema(committed) == committed
    assert not pattern_is_grammar_safe(f"^{ENTITY_PATTERN}$")  # the pattern the schemas used to hold


def test_entity_names_are_checked_after_parsing() -> None:
    """With no pattern in the schema, the parser is what refuses a bad entity name."""
    data = parse_task_plan(thesis("app6_1_3_example1_output.txt")).to_thesis_dict()
    entity = data["environment_before"]["objects"][0]
    assert re.fullmatch(ENTITY_PATTERN, entity)
    data["task_cohesion"]["object_name"] = ["red cube(marker"]
    with pytest.raises(PlanParseError, match="bad object_name: not an entity name"):
        plan_from_dict(data)
    data = parse_task_plan(thesis("app6_1_3_example1_output.txt")).to_thesis_dict()
    data["environment_after"]["objects"].append('<red_cube(marker_id:"1")>>')
    with pytest.raises(PlanParseError, match="bad environment_after"):
        plan_from_dict(data)


def all_nodes(node: Any) -> list[dict[str, Any]]:
    """Every dictionary inside *node* (schemas nest through properties, items, anyOf, $defs)."""
    if isinstance(node, list):
        return [d for item in node for d in all_nodes(item)]
    if not isinstance(node, dict):
        return []
    return [node, *[d for value in node.values() for d in all_nodes(value)]]


def test_response_format_names_the_schema() -> None:
    fmt = task_plan_response_format(strict=True)
    assert fmt["type"] == "json_schema"
    assert fmt["json_schema"]["name"] == "task_plan"
    assert fmt["json_schema"]["strict"] is True
    assert fmt["json_schema"]["schema"] == task_plan_json_schema(strict=True)


@pytest.mark.parametrize("name", [*sorted(THESIS_PLANS), "python_style"])
def test_plans_validate_against_both_schemas(name: str) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    text = reply("python_style.txt") if name == "python_style" else thesis(name)
    plan = parse_task_plan(text)
    data = plan.to_thesis_dict()
    jsonschema.validate(data, task_plan_json_schema())
    strict = {
        **data,
        "environment_before": to_pairs(data["environment_before"]),
        "environment_after": to_pairs(data["environment_after"]),
    }
    jsonschema.validate(strict, task_plan_json_schema(strict=True))
    assert plan_from_dict(strict) == plan


@pytest.mark.parametrize(
    "change",
    [
        lambda d: d["environment_after"]["object_states"].update({"<red_cube>": ["inside_hand()"]}),
        lambda d: d["environment_after"]["objects"].append(7),
        lambda d: d.pop("question"),
        lambda d: d["task_cohesion"].update(extra=[]),
        lambda d: d.update(task_cohesion={"task_sequence": [], "step_instructions": []}),
    ],
)
def test_schema_refuses_what_the_parser_would(change: Any) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    data = parse_task_plan(thesis("app6_1_3_example1_output.txt")).to_thesis_dict()
    change(data)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, task_plan_json_schema())


def test_bounded_numbers_become_a_grid_that_grammar_engines_enforce() -> None:
    """llama.cpp's schema-to-grammar ignores numeric bounds (a 270M model wrote
    ``"fraction": 100000000000000``), so a bounded number is offered as an enum grid."""
    from leracs.planning.chat.base import bounded_number_grid

    fraction = {"type": "number", "exclusiveMinimum": 0.0, "maximum": 1.0, "description": "share"}
    safe = grammar_safe_schema({"properties": {"fraction": fraction}})["properties"]["fraction"]
    assert safe["description"] == "share" and "type" not in safe and "maximum" not in safe
    assert safe["enum"][0] == 0.05 and safe["enum"][-1] == 1.0 and len(safe["enum"]) == 20
    assert grammar_safe_schema(safe) == safe
    assert bounded_number_grid({"type": "integer", "minimum": 1, "maximum": 4}) == [1, 2, 3, 4]
    assert bounded_number_grid({"type": "integer", "minimum": 0, "maximum": 1000}) is None
    assert bounded_number_grid({"type": "number", "minimum": 0.0}) is None
