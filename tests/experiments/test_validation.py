"""The validation runner: trials in simulation with the real world, robot, perception and
offline planner; the CSV (resumable), the per-trial files, the command, and a reduced
version of the experiment with its report."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import typer
from typer.testing import CliRunner

from leracs.errors import UsageError
from leracs.experiments.conditions import CONDITIONS, Condition
from leracs.experiments.executors import LocalProcessExecutor, SerialExecutor
from leracs.experiments.results import RESULT_COLUMNS, TrialResult, parse_header, read_results, read_trials
from leracs.experiments.validation import (
    TrialRecord,
    TrialSpec,
    ValidationConfig,
    ValidationError,
    metrics_table,
    plan_trials,
    read_instructions,
    resolve_seed,
    run_trial,
    run_validation,
    trial_seed,
)
from leracs.experiments.validation.spec import RUN_WIDE_FIELDS
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import PLANNERS, PlannerOptions
from leracs.robot.markers import MarkerMap
from leracs.scene.entities import Entity
from leracs.scene.environment import Environment
from leracs.session.components import Observation
from leracs.session.interpret import INTERPRETERS
from tests.experiments.conftest import data_dir, make_rows

# ---- planning the trials ----------------------------------------------------------------


def test_trial_seeds_are_stable_and_distinct() -> None:
    seeds = {trial_seed(0, s, n, t) for s in ("simple", "complex") for n in range(1, 11) for t in range(1, 6)}
    assert len(seeds) == 100
    assert trial_seed(0, "simple", 1, 1) == trial_seed(0, "simple", 1, 1)
    assert trial_seed(1, "simple", 1, 1) != trial_seed(0, "simple", 1, 1)


def test_the_full_design_is_two_settings_ten_scenarios_five_trials(tmp_path: Path) -> None:
    specs = plan_trials(ValidationConfig(seed=0), tmp_path)
    assert len(specs) == 100
    assert len({s.key for s in specs}) == 100
    first = specs[0]
    assert first.key == ("clean", "simple", 1, 1)
    assert first.instruction == "Give me one of the blocks."
    assert first.goal == "textual" and first.planner == "symbolic" and first.persona is None
    assert first.view == "wrist" and first.camera == "wrist" and first.recovery
    assert first.folder == str(tmp_path / "trials" / "clean" / "simple-s01-t01")
    assert [s.scenario for s in specs if s.setting == "complex" and s.trial == 1] == list(range(1, 11))
    chosen = plan_trials(ValidationConfig(settings=("complex",), scenarios=(7, 2), trials=2, seed=0), None)
    assert [s.key[1:] for s in chosen] == [("complex", 2, 1), ("complex", 2, 2), ("complex", 7, 1), ("complex", 7, 2)]
    assert all(s.folder is None for s in chosen)


def test_run_wide_choices_reach_every_trial() -> None:
    config = ValidationConfig(
        settings=("simple",),
        trials=1,
        seed=0,
        interpreter="ground_truth",
        view="top",
        markers="ground_truth",
        recovery=False,
        width=320,
        height=240,
        max_rounds=2,
    )
    assert set(RUN_WIDE_FIELDS) <= set(TrialSpec.model_fields) & set(ValidationConfig.model_fields)
    chosen = config.model_dump(include=set(RUN_WIDE_FIELDS))
    for spec in plan_trials(config, None):
        assert {name: getattr(spec, name) for name in RUN_WIDE_FIELDS} == chosen
    assert spec.view == "top" and spec.width == 320 and not spec.recovery


def test_each_condition_runs_the_whole_trial_set_with_the_same_layouts() -> None:
    config = ValidationConfig(conditions=("clean", "physics", "sensor+clutter"), trials=1, seed=5)
    specs = plan_trials(config, None)
    assert len(specs) == 60 and len({s.key for s in specs}) == 60
    by_condition = {c: [(s.key[1:], s.seed) for s in specs if s.condition == c] for c in config.conditions}
    assert by_condition["clean"] == by_condition["physics"] == by_condition["sensor+clutter"]
    with pytest.raises(UsageError, match="unknown condition 'rain'; choose from: clean, sensor, lighting"):
        plan_trials(ValidationConfig(conditions=("rain",), seed=0), None)


def test_the_run_seed_is_drawn_fresh_and_kept_for_a_resumed_run(tmp_path: Path) -> None:
    given = resolve_seed(ValidationConfig(seed=42), tmp_path)
    assert given.seed == 42
    drawn = {resolve_seed(ValidationConfig(), tmp_path).seed for _ in range(5)}
    assert None not in drawn and len(drawn) > 1, "a run without --seed draws its own"
    with pytest.raises(UsageError, match="run seed is not set"):
        plan_trials(ValidationConfig(), None)
    config = ValidationConfig(settings=("simple",), scenarios=(1,), trials=1, save_files=False)
    first = run_validation(config, tmp_path, trial_fn=fake_record)
    assert first.seed is not None
    import json

    assert json.loads((tmp_path / "run.json").read_text())["identity"]["seed"] == first.seed
    again = run_validation(config, tmp_path, trial_fn=fake_record)
    assert again.seed == first.seed and again.skipped == 1


def test_an_instructions_file_runs_against_the_goals(tmp_path: Path) -> None:
    tsv = tmp_path / "personas.tsv"
    tsv.write_text(
        "setting\tscenario\tpersona\tinstruction\n"
        "simple\t6\t001\tHand me the red cube, please.\n"
        "simple\t6\t002\tGive me the red block with marker 3.\n"
        "complex\t1\t001\tGive me a block.\n"
        "simple\t2\t003\tPut a block in a case.\n"
    )
    specs = plan_trials(ValidationConfig(settings=("simple",), instructions=tsv, trials=2, seed=0), tmp_path)
    assert [(s.key[1:], s.persona) for s in specs] == [
        (("simple", 6, 1), "001"),
        (("simple", 6, 2), "001"),
        (("simple", 6, 3), "002"),
        (("simple", 6, 4), "002"),
        (("simple", 2, 1), "003"),
        (("simple", 2, 2), "003"),
    ]
    assert all(s.goal == "goal" for s in specs)
    assert specs[2].instruction == "Give me the red block with marker 3."
    assert specs[0].folder is not None and specs[0].folder.endswith("simple-s06-t01-p001")
    only = plan_trials(ValidationConfig(settings=("simple", "complex"), scenarios=(1,), instructions=tsv, seed=0), None)
    assert [s.key for s in only] == [("clean", "complex", 1, 1)]


def test_the_thesis_persona_file_reads() -> None:
    path = data_dir() / "persona_instructions_simple.tsv"
    if not path.is_file():
        pytest.skip(f"persona instructions not found at {path}")
    rows = read_instructions(path)
    assert len(rows) == 50
    assert {r.setting for r in rows} == {"simple"}
    assert sorted({r.scenario for r in rows}) == list(range(1, 11))
    assert rows[0].persona == "001"


def test_bad_instruction_files_and_options_are_one_line_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.tsv"
    bad.write_text("setting\tinstruction\nsimple\tGive me a block\n")
    with pytest.raises(UsageError, match="missing columns scenario"):
        read_instructions(bad)
    bad.write_text("setting\tscenario\tinstruction\nsimple\tone\tGive me a block\n")
    with pytest.raises(UsageError, match="line 2: scenario must be a positive integer"):
        read_instructions(bad)
    bad.write_text("setting\tscenario\tinstruction\nsimple\t12\tGive me a block\n")
    with pytest.raises(UsageError, match="line 2: simple has no scenario 12"):
        plan_trials(ValidationConfig(instructions=bad, seed=0), None)
    with pytest.raises(UsageError, match="cannot read instructions file"):
        read_instructions(tmp_path / "missing.tsv")
    with pytest.raises(UsageError, match="unknown planner 'oracle'"):
        plan_trials(ValidationConfig(planner="oracle", seed=0), None)
    with pytest.raises(UsageError, match="unknown view 'side'; choose one of: wrist, fused, top"):
        plan_trials(ValidationConfig(view="side", seed=0), None)
    with pytest.raises(UsageError, match="unknown interpreter 'psychic'"):
        plan_trials(ValidationConfig(interpreter="psychic", seed=0), None)
    with pytest.raises(UsageError, match="simple has no scenario 11"):
        plan_trials(ValidationConfig(scenarios=(11,), seed=0), None)
    with pytest.raises(UsageError, match="no thesis task type"):
        plan_trials(ValidationConfig(settings=("fuse_rack",), seed=0), None)
    with pytest.raises(UsageError, match="no object catalogue 'kitchen'; give a JSON/YAML file or one of: "):
        plan_trials(ValidationConfig(objects="kitchen", seed=0), None)


# ---- one trial in simulation ---------------------------------------------------------------


def spec(setting: str = "simple", scenario: int = 6, folder: Path | None = None, **options: Any) -> TrialSpec:
    from leracs.experiments.scenarios import scenario as get_scenario

    text = options.pop("instruction", get_scenario(setting, scenario).textual_instruction)
    return TrialSpec(
        setting=setting,
        scenario=scenario,
        trial=1,
        seed=options.pop("seed", 7),
        instruction=text,
        folder=str(folder) if folder else None,
        **options,
    )


def test_a_trial_goes_through_a_chat_session_and_leaves_its_files(tmp_path: Path) -> None:
    from leracs.session.store import Store

    record = run_trial(spec(folder=tmp_path / "trial"))
    row = record.result
    assert (row.tse, row.ei, row.tsg, row.tries) == (1.0, 1.0, 1.0, 1)
    assert row.f1 >= 0.95 and row.precision >= 0.95 and row.recall >= 0.95
    assert row.task_type == 1 and row.specificity == "specific" and row.planner == "symbolic"
    assert row.condition == "clean" and row.view == "wrist" and row.stage == ""
    assert row.exec_time_s == pytest.approx(record.sim_s, abs=1e-3)
    assert 2.0 < row.exec_time_s < 90.0, "simulated seconds of robot motion for a hand-over"
    assert record.note == ""
    folder = tmp_path / "trial"
    for name in ("feedback.json", "trial.json", "spec.json", "condition.json"):
        assert (folder / name).is_file(), name
    # The trial is a chat session: its store holds the conversation the web page would show.
    store = Store(folder / "session")
    try:
        (summary,) = store.sessions()
        turns = store.load(summary.id).turns
    finally:
        store.close()
    kinds = [t.kind.value for t in turns]
    for kind in ("image", "environment", "plan", "approval", "outcome"):
        assert kind in kinds, kinds
    assert kinds.index("plan") < kinds.index("outcome")
    outcome = next(t for t in turns if t.kind.value == "outcome")
    assert outcome.data["total"] == outcome.data["completed"] > 0
    assert "hand_over()" in next(t for t in turns if t.kind.value == "plan").text


def test_a_clean_hand_over_needs_no_recovery() -> None:
    # The look after hand_over() cannot see the cube held out; the gripper still holds it.
    record = run_trial(spec())
    row = record.result
    assert row.tse == 1.0 and row.recoveries == 0 and row.stage == "", record.note


class _WrongThenRight:
    """Plans the blue block instead of the red one; with feedback (revise) gets it right."""

    name = "test_wrong_then_right"

    def __init__(self, learns: bool) -> None:
        from leracs.planning.symbolic.planner import SymbolicPlanner

        self.inner = SymbolicPlanner()
        self.heard: list[str] = []
        if learns:
            self.revise = self._revise

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        return self.inner.plan(instruction.replace("red", "blue"), environment, markers)

    def _revise(
        self, feedback: str, plan: TaskPlan | None, environment: Environment, markers: MarkerMap | None
    ) -> TaskPlan:
        self.heard.append(feedback)
        return self.inner.plan("Give me the red block.", environment, markers)


#: The planners the registered test factories made, by registry name.
_MADE: dict[str, list[_WrongThenRight]] = {}


def _register_planner(name: str, learns: bool) -> list[_WrongThenRight]:
    def factory(options: PlannerOptions) -> _WrongThenRight:
        _MADE[name].append(_WrongThenRight(learns))
        return _MADE[name][-1]

    _MADE[name] = []
    if name not in PLANNERS:
        PLANNERS.register(name, factory)
    return _MADE[name]


def test_a_symbolically_wrong_plan_is_not_approved(tmp_path: Path) -> None:
    _register_planner("test_stubborn", learns=False)
    record = run_trial(spec(planner="test_stubborn", folder=tmp_path, user="restating"))
    row = record.result
    assert (row.tse, row.tsg, row.ei, row.tries) == (0.0, 0.0, 1.0, 5)
    assert row.stage == "plan"
    assert record.note.startswith("no plan was approved (goal: ") and "blue_cube" in record.note
    assert record.sim_s == 0.0, "an unapproved plan never moves the arm"
    import json

    log = json.loads((tmp_path / "feedback.json").read_text())["plans"]
    assert [p["stage"] for p in log["proposals"]] == ["goal"] * 5
    assert "blue_cube" in log["proposals"][0]["details"][0]
    assert "blue cube (marker 4) is in the hand" in log["proposals"][0]["details"][1]
    assert "Give me the red block" in log["proposals"][0]["feedback"]


def test_a_planner_that_takes_feedback_gets_a_second_chance() -> None:
    made = _register_planner("test_learner", learns=True)
    row = run_trial(spec(planner="test_learner", user="restating")).result
    assert (row.tse, row.tsg, row.tries) == (1.0, 0.75, 2)
    assert len(made[0].heard) == 1
    assert "not what I asked" in made[0].heard[0] and "What I want: Give me the red block" in made[0].heard[0]


def test_the_human_like_user_corrects_the_wrong_object_in_a_few_words() -> None:
    made = _register_planner("test_learner_human", learns=True)
    row = run_trial(spec(planner="test_learner_human")).result
    assert (row.tse, row.tsg, row.tries, row.plan_tries) == (1.0, 0.75, 2, 2)
    assert row.feedback_kinds == "object,approve"
    heard = made[0].heard[0]
    assert "red" in heard or "other" in heard
    assert len(heard.split()) <= 8 and "What I want" not in heard


class _Heavy(Condition):
    """The red cube weighs 5 kg: the plan is right, the grasp cannot lift it."""

    name = "test_heavy"

    def world(self, world: Any) -> None:
        from leracs.sim.perturb import set_mass

        set_mass(world, world.layout.by_marker(3), 5.0)


def test_a_symbolically_right_plan_that_fails_physically_scores_tsg_1_and_tse_0() -> None:
    CONDITIONS.setdefault("test_heavy", _Heavy)
    record = run_trial(spec(condition="test_heavy"))
    row = record.result
    assert (row.tsg, row.tse, row.ei) == (1.0, 0.0, 1.0)
    assert row.stage == "execution" and row.condition == "test_heavy"
    assert record.sim_s > 0.0


class _Mislabelling:
    """The perception interpreter with the two cubes' names swapped."""

    name = "test_mislabel"

    def __init__(self) -> None:
        self.inner = INTERPRETERS.create("perception")

    def observe(self, frame: Any, rig: Any) -> Observation:
        seen = self.inner.observe(frame, rig)
        swap = {"red_cube": "blue_cube", "blue_cube": "red_cube"}
        renamed = {o: Entity(name=swap.get(o.name, o.name), marker_id=o.marker_id) for o in seen.environment.objects}
        env = seen.environment
        states = {str(renamed[o]): env.object_states[str(o)] for o in env.objects}
        seen.environment = Environment(
            assets=env.assets, asset_states=env.asset_states, objects=list(renamed.values()), object_states=states
        )
        return seen

    def detect(self, frame: Any, environment: Environment) -> Any:
        return self.inner.detect(frame, environment)


def test_a_wrong_interpretation_is_corrected_and_costs_a_round() -> None:
    INTERPRETERS.register("test_mislabel", _Mislabelling)
    row = run_trial(spec(interpreter="test_mislabel")).result
    assert (row.ei, row.tries, row.tsg, row.tse) == (0.75, 2, 1.0, 1.0)
    assert row.stage == ""
    assert row.precision == pytest.approx(0.5) and row.recall == pytest.approx(0.5)


# ---- the runner ------------------------------------------------------------------------------


def fake_record(spec: TrialSpec) -> TrialRecord:
    row = TrialResult(
        setting=spec.setting,
        scenario=spec.scenario,
        trial=spec.trial,
        tse=1.0,
        ei=1.0,
        tsg=0.75,
        exec_time_s=10.0,
        tries=2,
        precision=1.0,
        recall=1.0,
        f1=1.0,
        task_type=1 + (spec.scenario - 1) % 5,
        planner=spec.planner,
        seed=spec.seed,
    )
    return TrialRecord(row, wall_s=0.01, sim_s=10.0)


def test_the_runner_resumes_and_loses_no_finished_row(tmp_path: Path) -> None:
    config = ValidationConfig(settings=("simple",), scenarios=(1, 2), trials=3, save_files=False, seed=3)
    calls: list[tuple[str, str, int, int]] = []

    def interrupted(spec: TrialSpec) -> TrialRecord:
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(spec.key)
        return fake_record(spec)

    with pytest.raises(KeyboardInterrupt):
        run_validation(config, tmp_path, SerialExecutor(), trial_fn=interrupted)
    assert [(r.scenario, r.trial) for r in read_trials(tmp_path / "results.csv")] == [(1, 1), (1, 2)]

    def crashing(spec: TrialSpec) -> TrialRecord:
        calls.append(spec.key)
        if spec.key == ("clean", "simple", 2, 2):
            raise RuntimeError("the simulator segfaulted\nstack trace")
        return fake_record(spec)

    calls.clear()
    run = run_validation(config, tmp_path, trial_fn=crashing)
    assert run.skipped == 2 and len(calls) == 4
    assert [(s.key, e) for s, e in run.failed] == [
        (("clean", "simple", 2, 2), "RuntimeError: the simulator segfaulted")
    ]
    assert len(read_trials(run.results)) == 5

    calls.clear()
    run = run_validation(config, tmp_path, trial_fn=crashing)
    assert calls == [("clean", "simple", 2, 2)] and run.skipped == 5

    calls.clear()
    run = run_validation(config, tmp_path, trial_fn=fake_record)
    assert run.skipped == 5 and not run.failed and len(run.ran) == 1
    rows = read_trials(run.results)
    assert [(r.scenario, r.trial) for r in rows] == [(1, 1), (1, 2), (1, 3), (2, 1), (2, 2), (2, 3)]

    with pytest.raises(ValidationError, match="other options \\(planner 'symbolic' -> 'openai'\\)"):
        run_validation(config.model_copy(update={"planner": "openai"}), tmp_path, trial_fn=fake_record)


def test_the_metrics_table_has_a_row_per_condition_and_setting() -> None:
    rows = make_rows(scenarios=(1, 2), trials=2)
    table = metrics_table(rows, ("complex", "simple")).splitlines()
    names = ["condition", "setting", "trials", "TSE", "EI", "TSG", "tries", "precision", "recall", "F1", "exec", "s"]
    assert table[0].split() == names
    assert [line.split()[1] for line in table[1:]] == ["complex", "simple"]
    simple = [r for r in rows if r.setting == "simple"]
    cells = table[2].split()
    assert cells[0] == "clean" and cells[2] == "4"
    assert cells[3] == f"{100 * sum(r.tse for r in simple) / 4:.1f}%"
    assert cells[6] == f"{sum(r.tries for r in simple) / 4:.2f}"


def test_trials_whose_object_was_taken_away_are_not_counted_in_tse() -> None:
    from leracs.experiments.validation import name_value_lines, summarise

    rows = [
        r.model_copy(update={"condition": "disturbance", "tse": 0.0 if i == 0 else 1.0, "excluded": i == 0})
        for i, r in enumerate(make_rows(scenarios=(1,), trials=4))
    ]
    summary = summarise(rows, "disturbance")
    assert summary.trials == len(rows) and summary.counted == len(rows) - 1 and summary.tse == 1.0
    assert "tse_disturbance: 1.000" in name_value_lines(rows)
    # Beside the headline: every excluded trial counted as a failure.
    assert summary.tse_all == (len(rows) - 1) / len(rows)
    assert f"tse_all_disturbance: {(len(rows) - 1) / len(rows):.3f}" in name_value_lines(rows)


def test_a_reduced_experiment_writes_the_csv_and_the_report(tmp_path: Path) -> None:
    """The CI version of the experiment: both settings, one scenario, two trials, two workers."""
    config = ValidationConfig(settings=("simple", "complex"), scenarios=(6,), trials=2, seed=11)
    executor = LocalProcessExecutor(2)
    try:
        run = run_validation(config, tmp_path / "run", executor)
    finally:
        executor.close()
    assert not run.failed and len(run.ran) == 4
    header = parse_header(run.results)
    assert header[: len(RESULT_COLUMNS)] == list(RESULT_COLUMNS)
    assert {"specificity", "planner", "seed", "instruction", "env_rounds", "task_rounds", "wall_time_s"} <= set(header)
    rows = read_trials(run.results)
    assert all(r.condition == "clean" and r.stage in (None, "", "perception", "plan", "execution") for r in rows)
    assert [(r.setting, r.scenario, r.trial) for r in rows] == [
        ("simple", 6, 1),
        ("simple", 6, 2),
        ("complex", 6, 1),
        ("complex", 6, 2),
    ]
    for row in rows:
        assert row.tries == round(1 + 4 * (1 - row.ei) + 4 * (1 - row.tsg))
        assert row.task_type == 1 and row.planner == "symbolic"
    assert sum(r.tse for r in rows) >= 3, metrics_table(rows)
    assert sorted(p.name for p in (tmp_path / "run" / "trials" / "clean").iterdir()) == [
        "complex-s06-t01",
        "complex-s06-t02",
        "simple-s06-t01",
        "simple-s06-t02",
    ]

    from leracs.experiments.report import write_report

    frames = [("leracs", read_results(run.results))]
    thesis = data_dir() / "sc_experiment_data.csv"
    if thesis.is_file():
        frames.insert(0, ("thesis", read_results(thesis)))
    report = write_report(frames, tmp_path / "report", figures=False)
    text = report.read_text()
    assert "leracs" in text and report.with_suffix(".html").is_file()


def test_trials_run_on_a_local_ray_instance(tmp_path: Path) -> None:
    pytest.importorskip("ray", reason="ray is not installed (pip install 'ray>=2.40')")
    from leracs.experiments.executors import RayExecutor

    executor = RayExecutor(2)
    try:
        config = ValidationConfig(settings=("complex",), scenarios=(6,), trials=1, seed=2)
        run = run_validation(config, tmp_path, executor)
    finally:
        executor.close()
    assert not run.failed, run.failed
    assert [(r.setting, r.scenario, r.tse) for r in read_trials(run.results)] == [("complex", 6, 1.0)]


# ---- the command -----------------------------------------------------------------------------


def test_the_experiment_command(tmp_path: Path) -> None:
    from leracs.cli.experiment import register

    app = typer.Typer()
    register(app)
    runner = CliRunner()
    args = [
        "experiment",
        "validation",
        "--settings",
        "simple",
        "--scenarios",
        "6",
        "--trials",
        "1",
        "--workers",
        "1",
        "--no-files",
        "--out",
        str(tmp_path),
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "[1/1] clean simple s6 t1: TSE 1  EI 1.00  TSG 1.00  tries 1" in result.output
    assert "run seed: " in result.output
    assert "wall time" in result.output and "1 trials run" in result.output
    assert any(line.startswith("clean") and "100.0%" in line for line in result.output.splitlines())
    assert len(read_trials(tmp_path / "results.csv")) == 1
    assert not (tmp_path / "trials").exists()

    again = runner.invoke(app, args)
    assert again.exit_code == 0
    assert "1 trials already in" in again.output and "0 trials run" in again.output

    bad = runner.invoke(app, ["experiment", "validation", "--view", "side", "--out", str(tmp_path)])
    assert isinstance(bad.exception, UsageError) and "unknown view 'side'" in str(bad.exception)
    bad = runner.invoke(app, ["experiment", "validation", "--conditions", "clean,fog", "--out", str(tmp_path)])
    assert isinstance(bad.exception, UsageError) and "unknown condition 'fog'" in str(bad.exception)
    bad = runner.invoke(app, ["experiment", "validation", "--scenarios", "2-1", "--out", str(tmp_path)])
    assert isinstance(bad.exception, UsageError) and "empty scenarios range" in str(bad.exception)


def test_the_view_chooses_the_snapshot_camera_and_what_perception_fuses() -> None:
    from leracs.experiments.validation.trial import make_interpreter

    views = {view: spec(view=view) for view in ("wrist", "fused", "top")}
    assert [v.camera for v in views.values()] == ["wrist", "wrist", "top"]
    fused = {view: getattr(make_interpreter(s), "fused_cameras", None) for view, s in views.items()}
    assert fused == {"wrist": (), "fused": ("wrist", "top"), "top": ()}


def test_perception_expects_the_settings_own_objects_unless_told() -> None:
    from leracs.experiments.validation.trial import make_interpreter

    def kinds(**options: Any) -> set[str]:
        describer = make_interpreter(spec(**options)).describer  # type: ignore[attr-defined]
        return {str(k.kind) for k in describer.catalogue.kinds}

    tabletop = kinds()
    assert "fuse_holder" not in tabletop and "dummy_fuse" not in tabletop and "cube" in tabletop
    assert "fuse_holder" in kinds(objects="thesis")
    assert [t.objects for t in plan_trials(ValidationConfig(objects="thesis", seed=0, scenarios=(1,)), None)][:1] == [
        "thesis"
    ]


def test_an_instructions_file_may_name_the_fuse_rack(tmp_path: Path) -> None:
    tsv = tmp_path / "goals.tsv"
    tsv.write_text(
        "setting\tscenario\tinstruction\n"
        "fuse_rack\t1\tThe fuse holders need to be open and the dummy fuse in the middle one.\n"
    )
    specs = plan_trials(ValidationConfig(settings=("fuse_rack",), instructions=tsv, seed=0), None)
    assert [s.key for s in specs] == [("clean", "fuse_rack", 1, 1)]
    with pytest.raises(UsageError, match="no thesis task type"):
        plan_trials(ValidationConfig(settings=("fuse_rack",), seed=0), None)  # scenarios run need a task type
