"""Fixtures of the experiment tests: the thesis's published data and small synthetic rows."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from leracs.experiments.results import TrialResult

#: Folder holding sc_experiment_data.csv; default: ``shared/data`` beside the repository.
DATA_DIR_VARIABLE = "LERACS_DATA_DIR"


def data_dir() -> Path:
    configured = os.environ.get(DATA_DIR_VARIABLE)
    if configured:
        return Path(configured)
    return Path(__file__).resolve().parents[2].parent / "shared" / "data"


@pytest.fixture(scope="session")
def thesis_csv() -> Path:
    """The thesis's system-validation data (100 trials)."""
    path = data_dir() / "sc_experiment_data.csv"
    if not path.is_file():
        pytest.skip(
            f"thesis data not found at {path}; set {DATA_DIR_VARIABLE} to the folder "
            "holding sc_experiment_data.csv"
        )
    return path


def make_rows(
    settings: tuple[str, ...] = ("simple", "complex"),
    scenarios: tuple[int, ...] = (1, 2, 6, 7),
    trials: int = 3,
    seed: int = 0,
    tse_shift: float = 0.0,
) -> list[TrialResult]:
    """A small, varied, deterministic result set; scenario s has task type 1 + (s-1) % 5."""
    rng = np.random.default_rng(seed)
    rows = []
    for setting in settings:
        for scenario in scenarios:
            for trial in range(1, trials + 1):
                env_rounds, task_rounds = (int(v) for v in rng.integers(0, 3, size=2))
                precision = float(rng.uniform(0.4, 0.9))
                recall = float(rng.uniform(0.7, 1.0))
                rows.append(
                    TrialResult(
                        setting=setting,
                        scenario=scenario,
                        trial=trial,
                        tse=float(min(1.0, rng.integers(0, 2) + tse_shift)),
                        ei=1.0 - 0.25 * env_rounds,
                        tsg=1.0 - 0.25 * task_rounds,
                        exec_time_s=float(rng.uniform(20.0, 50.0)),
                        tries=1 + env_rounds + task_rounds,
                        precision=precision,
                        recall=recall,
                        f1=2 * precision * recall / (precision + recall),
                        task_type=1 + (scenario - 1) % 5,
                        planner="symbolic",
                        seed=trial,
                    )
                )
    return rows


@pytest.fixture
def synthetic_rows() -> list[TrialResult]:
    """2 settings x 4 scenarios (task types a, b) x 3 trials."""
    return make_rows()


@pytest.fixture
def rows_factory() -> Callable[..., list[TrialResult]]:
    """:func:`make_rows`, for tests that need variants."""
    return make_rows
