"""Statistics: thesis Tables 9-11 reproduced from its published data, and edge cases."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest

from leracs.experiments.results import TrialResult, read_results
from leracs.experiments.stats import (
    StatsError,
    analyse,
    anova,
    compare,
    mean_ci,
    metric,
    posthoc_pairs,
    summarize,
    tukey_hsd,
    two_group_test,
    two_sample_test,
)

RowsFactory = Callable[..., list[TrialResult]]

#: Thesis Table 9: per metric, (df, sum of squares, F, p as printed) for setting,
#: task type and their interaction.
TABLE_9: dict[str, list[tuple[int, float, float, str]]] = {
    "tse": [(1, 0.01, 0.148, "0.702"), (4, 0.06, 0.221, "0.926"), (4, 0.34, 1.254, "0.294")],
    "ei": [(1, 0.11, 6.060, "0.016"), (4, 1.07, 15.329, "< 0.001"), (4, 0.43, 6.149, "0.0002")],
    "tsg": [(1, 0.03, 5.444, "0.022"), (4, 0.64, 28.444, "< 0.001"), (4, 0.36, 16.000, "< 0.001")],
    "precision": [
        (1, 0.43, 26.365, "< 0.001"),
        (4, 0.10, 1.595, "0.183"),
        (4, 0.03, 0.434, "0.784"),
    ],
    "recall": [(1, 0.01, 0.606, "0.439"), (4, 0.03, 0.503, "0.733"), (4, 0.01, 0.151, "0.962")],
    "f1": [(1, 0.29, 24.637, "< 0.001"), (4, 0.06, 1.168, "0.330"), (4, 0.02, 0.461, "0.764")],
}
TERMS = ("setting", "task_type", "setting:task_type")

#: Thesis Table 10: (metric, factor) -> rows (group1, group2, meandiff, p, lower, upper).
_TASK_PAIRS = [(1, 2), (1, 3), (1, 4), (1, 5), (2, 3), (2, 4), (2, 5), (3, 4), (3, 5), (4, 5)]
TABLE_10: dict[tuple[str, str], list[tuple[object, object, float, float, float, float]]] = {
    ("ei", "setting"): [("complex", "simple", 0.0650, 0.0692, -0.0052, 0.1352)],
    ("ei", "task_type"): [
        (a, b, *values)
        for (a, b), values in zip(
            _TASK_PAIRS,
            [
                (-0.0125, 0.9989, -0.1433, 0.1183),
                (-0.0750, 0.5049, -0.2058, 0.0558),
                (-0.2750, 0.0000, -0.4058, -0.1442),
                (-0.0125, 0.9989, -0.1433, 0.1183),
                (-0.0625, 0.6743, -0.1933, 0.0683),
                (-0.2625, 0.0000, -0.3933, -0.1317),
                (0.0000, 1.0000, -0.1308, 0.1308),
                (-0.2000, 0.0005, -0.3308, -0.0692),
                (0.0625, 0.6743, -0.0683, 0.1933),
                (0.2625, 0.0000, 0.1317, 0.3933),
            ],
            strict=True,
        )
    ],
    ("tsg", "setting"): [("complex", "simple", 0.0350, 0.1612, -0.0142, 0.0842)],
    ("tsg", "task_type"): [
        (a, b, diff, p, -0.0854 + diff, 0.0854 + diff)
        for (a, b), (diff, p) in zip(
            _TASK_PAIRS,
            [(0.0, 1.0)] * 2
            + [(-0.2, 0.0), (0.0, 1.0), (0.0, 1.0), (-0.2, 0.0), (0.0, 1.0)]
            + [(-0.2, 0.0), (0.0, 1.0), (0.2, 0.0)],
            strict=True,
        )
    ],
    ("precision", "setting"): [("complex", "simple", -0.1305, 0.0000, -0.1810, -0.0800)],
    ("f1", "setting"): [("complex", "simple", -0.1079, 0.0000, -0.1507, -0.0651)],
}


@pytest.fixture(scope="module")
def thesis(thesis_csv: Path) -> pd.DataFrame:
    return read_results(thesis_csv)


@pytest.mark.parametrize("column", list(TABLE_9))
def test_two_way_anova_reproduces_thesis_table_9(thesis: pd.DataFrame, column: str) -> None:
    result = anova(thesis, column)
    assert result.n == 100 and result.residual_df == 90
    assert [term.term for term in result.terms] == list(TERMS)
    for term, (df, sum_sq, f, p_text) in zip(result.terms, TABLE_9[column], strict=True):
        assert term.df == df
        assert round(term.sum_sq, 2) == pytest.approx(sum_sq, abs=1e-9)
        assert round(term.f, 3) == pytest.approx(f, abs=1e-9)
        if p_text == "< 0.001":
            assert term.p < 0.001
        else:
            decimals = len(p_text.split(".")[1])
            assert round(term.p, decimals) == pytest.approx(float(p_text), abs=1e-12)
        assert term.significant() == (term.p < 0.05)


def test_type_two_and_sequential_anova_agree_on_the_balanced_thesis_data(
    thesis: pd.DataFrame,
) -> None:
    for column in TABLE_9:
        second, first = anova(thesis, column, typ=2), anova(thesis, column, typ=1)
        for a, b in zip(second.terms, first.terms, strict=True):
            assert a.f == pytest.approx(b.f, rel=1e-9)


def test_tukey_rows_reproduce_thesis_table_10(thesis: pd.DataFrame) -> None:
    analysis = analyse(thesis)
    # the thesis shows Tukey rows exactly for the significant main effects
    assert posthoc_pairs(analysis.anovas) == list(TABLE_10)
    assert [(t.metric, t.factor) for t in analysis.tukeys] == list(TABLE_10)
    for (column, factor), expected_rows in TABLE_10.items():
        result = tukey_hsd(thesis, column, factor)
        assert len(result.rows) == len(expected_rows)
        for row, (g1, g2, diff, p, lower, upper) in zip(result.rows, expected_rows, strict=True):
            assert (row.group1, row.group2) == (str(g1), str(g2))
            assert round(row.meandiff, 4) == pytest.approx(diff, abs=1e-9)
            assert round(row.p_adj, 4) == pytest.approx(p, abs=1e-9)
            assert round(row.lower, 4) == pytest.approx(lower, abs=1e-9)
            assert round(row.upper, 4) == pytest.approx(upper, abs=1e-9)
            assert row.reject == (p < 0.05)


def test_setting_t_tests_of_table_11_are_welch(thesis: pd.DataFrame) -> None:
    precision = two_group_test(thesis, "precision", "setting", "welch", ("simple", "complex"))
    f1 = two_group_test(thesis, "f1", "setting", "welch", ("simple", "complex"))
    assert (round(precision.p, 6), round(f1.p, 6)) == (0.000002, 0.000003)
    assert precision.mean1 == pytest.approx(0.581004) and precision.statistic < 0
    student = two_group_test(thesis, "precision", "setting", "student")
    assert round(student.p, 6) == 0.000001  # why the thesis's numbers are Welch's


def test_confidence_intervals_match_the_thesis_text(thesis: pd.DataFrame) -> None:
    table = summarize(thesis, ("setting",))
    half_widths = {  # Sec. 3.1, "± 0.07" etc., simple / complex
        "tse": (0.07, 0.08),
        "ei": (0.05, 0.05),
        "tsg": (0.02, 0.04),
        "precision": (0.04, 0.03),
        "recall": (0.04, 0.03),
        "f1": (0.03, 0.03),
    }
    for column, (simple, complex_) in half_widths.items():
        assert round(table.row("simple").metrics[column].half_width, 2) == simple
        assert round(table.row("complex").metrics[column].half_width, 2) == complex_
    assert [row.group for row in table.rows] == [("simple",), ("complex",)]
    by_type = summarize(thesis, ("setting", "task_type"))
    assert len(by_type.rows) == 10 and by_type.row("complex", 4).n == 10
    assert by_type.row("complex", 4).metrics["tsg"].mean == pytest.approx(0.65)
    frame = by_type.to_frame()
    assert list(frame.columns[:4]) == ["setting", "task_type", "n", "tse"]


def test_mean_ci_is_t_based() -> None:
    result = mean_ci([1.0, 2.0, 3.0])
    assert result.mean == 2.0 and result.std == 1.0
    assert result.half_width == pytest.approx(4.302653 / math.sqrt(3), rel=1e-6)
    assert (result.lower, result.upper) == pytest.approx(
        (2 - result.half_width, 2 + result.half_width)
    )
    assert mean_ci([0.5, 0.5]).half_width == 0.0
    assert math.isnan(mean_ci([0.5]).half_width)
    assert mean_ci([]).n == 0


def test_constant_metrics_and_single_levels_degrade_gracefully(
    rows_factory: RowsFactory,
) -> None:
    frame = pd.DataFrame([row.model_dump() for row in rows_factory(tse_shift=1.0)])
    assert frame["tse"].eq(1.0).all()
    analysis = analyse(frame)
    assert "tse" not in [result.metric for result in analysis.anovas]
    assert any("TSE is constant" in note for note in analysis.notes)
    assert analysis.factors == ("setting", "task_type")

    one_setting = frame[frame["setting"] == "simple"]
    single = analyse(one_setting)
    assert single.factors == ("task_type",)
    assert all(result.factors == ("task_type",) for result in single.anovas)
    assert single.anovas[0].residual_df == len(one_setting) - 2
    assert single.t_tests == ()
    with pytest.raises(StatsError, match="fewer than two levels"):
        anova(one_setting, "ei")

    flat = frame.assign(ei=1.0)
    row = tukey_hsd(flat, "ei", "setting").rows[0]
    assert math.isnan(row.p_adj) and not row.reject


def test_unbalanced_data_still_fits(thesis: pd.DataFrame) -> None:
    dropped = thesis.drop(index=[0, 1, 2, 60])
    result = anova(dropped, "ei")
    assert result.n == 96 and result.residual_df == 86


def test_two_sample_tests() -> None:
    assert two_sample_test([1, 1, 1], [1, 1, 1]) == (0.0, 1.0)
    assert two_sample_test([1, 1, 1], [0, 0, 0])[1] == 0.0
    _, p = two_sample_test([0.1, 0.2, 0.3, 0.4], [0.8, 0.9, 1.0, 0.95], "mannwhitney")
    assert p < 0.05
    assert math.isnan(two_sample_test([1.0], [2.0, 3.0])[1])
    with pytest.raises(StatsError, match="known: welch, student, mannwhitney"):
        two_sample_test([1, 2], [1, 2], "anova")  # type: ignore[arg-type]


def test_compare_reports_differences_per_setting(thesis: pd.DataFrame) -> None:
    better = thesis.assign(tse=1.0)
    results = compare(thesis, better, ("thesis", "ours"), ("tse", "ei"))
    scopes = [(item.metric, item.scope) for item in results]
    assert scopes == [
        ("tse", "simple"),
        ("tse", "complex"),
        ("tse", "all"),
        ("ei", "simple"),
        ("ei", "complex"),
        ("ei", "all"),
    ]
    tse_all = results[2]
    assert tse_all.difference == pytest.approx(0.07)
    assert tse_all.significant() and tse_all.test == "welch"
    assert results[5].p == pytest.approx(1.0) and results[5].difference == 0.0


def test_unknown_names_are_errors(thesis: pd.DataFrame) -> None:
    with pytest.raises(StatsError, match="unknown metric 'speed'; known: tse"):
        metric("speed")
    with pytest.raises(StatsError, match="missing columns speed"):
        summarize(thesis, ("setting",), ("speed",))
    with pytest.raises(StatsError, match="exactly two levels of task_type"):
        two_group_test(thesis, "ei", "task_type")
