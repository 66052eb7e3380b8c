import json
import sqlite3
from pathlib import Path

import pytest

from leracs.errors import UsageError
from leracs.session.events import CheckSummary, ImageRef, Role, StepEventModel, TurnKind
from leracs.session.store import DB_NAME, Store, UnknownSessionError, check_session_id


def test_everything_written_is_read_back_by_a_new_connection(tmp_path: Path) -> None:
    store = Store(tmp_path)
    assert store.journal_mode == "wal"
    store.create_session("s1", "title", {"planner": "symbolic"}, "new")
    t1 = store.add_turn("s1", Role.ROBOT, TurnKind.TEXT, "hello")
    t2 = store.add_turn("s1", Role.USER, TurnKind.INSTRUCTION, "do it", {"x": 1})
    assert (t1.seq, t2.seq) == (1, 2)
    env = {"assets": ["<table>"], "asset_states": {}, "objects": [], "object_states": {}}
    env_id = store.add_environment("s1", "observed", env, {"3": {"position_m": [0.4, 0.1, 0.045]}})
    plan_id = store.add_plan("s1", "do it", {"task_cohesion": {"task_sequence": ["all_update()"]}})
    store.add_check("s1", plan_id, CheckSummary(ok=True, predicted=env))
    store.add_image("s1", ImageRef(snapshot=0, kind="rgb", path="images/0_rgb.png", camera="top", width=4, height=3))
    store.add_event("s1", StepEventModel(run=0, index=0, total=1, call="all_update()", status="done"), plan_id)
    store.update_session("s1", state="plan_review", environment_id=env_id, plan_id=plan_id)

    again = Store(tmp_path)  # what a restarted process sees
    record = again.load("s1")
    assert [t.text for t in record.turns] == ["hello", "do it"] and record.turns[1].data == {"x": 1}
    assert record.row.state == "plan_review" and record.row.summary().planner == "symbolic"
    assert record.environment == env and record.markers == {"3": {"position_m": [0.4, 0.1, 0.045]}}
    assert record.plan is not None and record.plan.check is not None and record.plan.check.ok
    assert [i.kind for i in record.images] == ["rgb"]
    assert [e.call for e in record.events] == ["all_update()"]
    assert again.counts("s1") == {"turns": 2, "images": 1, "environments": 1, "plans": 1, "checks": 1, "events": 1}


def test_approved_plans_become_numbered_json_files(tmp_path: Path) -> None:
    store = Store(tmp_path)
    store.create_session("s1", "t", {}, "new")
    first = store.add_plan("s1", "a", {"n": "first"})
    second = store.add_plan("s1", "b", {"n": "second"})
    assert store.approve_plan("s1", first) == tmp_path / "s1" / "0.json"
    assert store.approve_plan("s1", first) == tmp_path / "s1" / "0.json"  # once only
    assert store.approve_plan("s1", second) == tmp_path / "s1" / "1.json"
    assert json.loads((tmp_path / "s1" / "1.json").read_text()) == {"n": "second"}
    assert [p.approved_no for p in store.approved_plans("s1")] == [0, 1]


def test_the_database_file_is_in_wal_mode(tmp_path: Path) -> None:
    Store(tmp_path).create_session("s1", "t", {}, "new")
    raw = sqlite3.connect(tmp_path / DB_NAME)
    assert raw.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_unknown_and_bad_session_ids(tmp_path: Path) -> None:
    store = Store(tmp_path)
    with pytest.raises(UnknownSessionError, match="unknown session 'nope'"):
        store.session("nope")
    for bad in ("", "../etc", "a/b", "x" * 65, "-lead"):
        with pytest.raises(UsageError, match="bad session id"):
            check_session_id(bad)


def test_sessions_are_listed_newest_first(tmp_path: Path) -> None:
    store = Store(tmp_path)
    store.create_session("old", "t", {}, "new")
    store.create_session("new", "t", {}, "new")
    store.add_turn("old", Role.SYSTEM, TurnKind.TEXT, "touched later")
    assert [s.id for s in store.sessions()] == ["old", "new"]
    assert store.sessions()[0].turns == 1


def test_a_database_made_before_plans_kept_their_goal_gets_the_column(tmp_path: Path) -> None:
    from leracs.session import store as store_module

    old_schema = store_module._SCHEMA.replace(",\n    intent TEXT", "")
    assert "intent" not in old_schema
    db = sqlite3.connect(tmp_path / DB_NAME)
    db.executescript(old_schema)
    db.execute("PRAGMA user_version=1")
    db.execute(
        "INSERT INTO sessions (id, title, created_at, updated_at, config, state) VALUES ('s1', 't', 0, 0, '{}', 'new')"
    )
    db.execute("INSERT INTO plans (session_id, at, instruction, body) VALUES ('s1', 0, 'old', '{}')")
    db.commit()
    db.close()
    store = Store(tmp_path)
    assert store.plan("s1", 1).intent is None
    intent = {"goal": {"literals": [], "separate": [], "summary": "", "question": ""}, "instruction": "x"}
    plan_id = store.add_plan("s1", "new", {}, intent)
    assert Store(tmp_path).plan("s1", plan_id).intent == intent
