import pytest

from leracs.session.machine import MAX_FEEDBACK_ROUNDS, TRANSITIONS, Action, Machine, SessionStateError, State


def test_the_thesis_loop_in_order() -> None:
    m = Machine()
    for action, state in [
        (Action.SNAPSHOT, State.ENVIRONMENT_REVIEW),
        (Action.FEEDBACK, State.ENVIRONMENT_REVIEW),
        (Action.APPROVE, State.AWAITING_INSTRUCTION),
        (Action.INSTRUCTION, State.PLAN_REVIEW),
        (Action.FEEDBACK, State.PLAN_REVIEW),
        (Action.APPROVE, State.PLAN_APPROVED),
        (Action.EXECUTE, State.EXECUTING),
        (Action.OBSERVED, State.AWAITING_INSTRUCTION),
        (Action.CLOSE, State.CLOSED),
    ]:
        assert m.apply(action) is state
    assert m.allowed() == []


def test_a_refused_action_names_what_is_allowed() -> None:
    m = Machine()
    with pytest.raises(SessionStateError, match=r"cannot execute now: no snapshot.*allowed: snapshot, close"):
        m.apply(Action.EXECUTE)
    assert m.state is State.NEW


def test_executing_accepts_only_the_observation() -> None:
    m = Machine(State.EXECUTING)
    assert m.allowed() == [Action.OBSERVED]
    for action in (Action.SNAPSHOT, Action.EXECUTE, Action.CLOSE, Action.INSTRUCTION):
        with pytest.raises(SessionStateError, match="executing"):
            m.check(action)


@pytest.mark.parametrize("review", [State.ENVIRONMENT_REVIEW, State.PLAN_REVIEW])
def test_at_most_four_feedback_rounds(review: State) -> None:
    m = Machine(review)
    for _ in range(MAX_FEEDBACK_ROUNDS):
        m.apply(Action.FEEDBACK)
    assert Action.FEEDBACK not in m.allowed() and m.rounds_left() == 0
    with pytest.raises(SessionStateError, match="no feedback rounds left"):
        m.apply(Action.FEEDBACK)
    assert Action.APPROVE in m.allowed()


def test_a_new_snapshot_or_instruction_gives_fresh_rounds() -> None:
    m = Machine(State.ENVIRONMENT_REVIEW, environment_rounds=4)
    m.apply(Action.SNAPSHOT)
    assert m.rounds_left() == MAX_FEEDBACK_ROUNDS
    m = Machine(State.PLAN_REVIEW, plan_rounds=4)
    m.apply(Action.INSTRUCTION)
    assert m.rounds_left() == MAX_FEEDBACK_ROUNDS


def test_every_state_but_closed_can_be_left() -> None:
    sources = {s for s, _ in TRANSITIONS}
    assert sources == set(State) - {State.CLOSED}
