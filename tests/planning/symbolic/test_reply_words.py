"""Replies in other registers: approvals in jargon, Dutch or emoji, 'N more' pushes, 'and the
other one, same', another ending for the same object, and answers beside a clause that says
something stays as it is."""

from __future__ import annotations

import pytest

from leracs.planning.dialogue_state import Act

from .test_answers import answered
from .test_corrections_short import push
from .test_short_feedback import goal_of, inside, read


@pytest.mark.parametrize("reply", ["send it", "ship it", "make it so", "copy, proceed", "ja, doe maar", "👍", "🚀"])
def test_approvals_in_other_registers(reply: str) -> None:
    reading = read("Put both cubes in the red case", reply)
    assert reading.act is Act.APPROVE, reading.reply


@pytest.mark.parametrize("reply", ["👎", "send it to the blue case"])
def test_no_approval_where_the_reply_says_more(reply: str) -> None:
    assert read("Put both cubes in the red case", reply).act is not Act.APPROVE


@pytest.mark.parametrize(
    ("reply", "count"),
    [("twice more", 3), ("and again. twice more actually", 3), ("two more times", 3), ("and again", 2)],
)
def test_more_pushes_the_way_the_last_went(reply: str, count: int) -> None:
    reading = read("push the red cube right once", reply)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [push("3", *["right"] * count)]


def test_and_the_other_one_same_adds_the_task() -> None:
    reading = read("push the red cube right twice", "and the other one, same")
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [push("3", "right", "right"), push("4", "right", "right")]


@pytest.mark.parametrize("reply", ["No, not bring. Only pick it up and hold it.", "only pick it up and hold it"])
def test_another_ending_for_the_same_object_replaces_it(reply: str) -> None:
    reading = read("give me the red cube", reply)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [{"type": "hold", "object": ["3"]}]


def test_a_clause_that_something_stays_as_it_is_is_no_answer() -> None:
    reading = answered("fuse_rack", "open the holder", "The middle one. Holder 4 stays closed, correct?")
    assert goal_of(reading) == [{"type": "drawer_open", "holder": ["0"]}]
    assert goal_of(read("put the cubes in a box", "not the blue box")) == [inside("3", "2"), inside("4", "2")]
