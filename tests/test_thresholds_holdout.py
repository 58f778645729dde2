"""Held-out false-alarm rates: levels from one part of the healthy records, rates on the other.

The references are closed forms, not the code's output: for normal data and the level
``mean + k std`` of n records, a new record exceeds it with probability
``P(t_{n-1} > k / sqrt(1 + 1/n))`` (the prediction interval of a normal sample), which tends to
``1 - Phi(k)`` for large n; a record of the sample itself cannot exceed it at all when
``n <= k^2 + 1`` (Samuelson 1968: ``|x_i - mean| <= std (n - 1) / sqrt(n)``).
"""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from cmsim.errors import InputError
from cmsim.thresholds import detection_rates, false_alarm_rates, holdout_split, threshold_study
from cmsim.thresholds.rates import _clopper_pearson

K = 3.0
TAIL = float(stats.norm.sf(K))  # 1 - Phi(3) = 0.00135


def _healthy(n_bins: int, per_bin: int, seed: int, repeats: int = 1) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    n = n_bins * per_bin
    return pd.DataFrame(
        {
            "torque_nm": np.repeat(np.arange(n_bins, dtype=float) * 10.0 + 10.0, per_bin),
            "fault_type": "healthy",
            "x": rng.standard_normal(n),
            "group_id": [f"g{i // repeats}" for i in range(n)],
        }
    )


def _row(table: pd.DataFrame, kind: str) -> pd.Series:
    return table[(table["bin"] == "all") & (table["level_kind"] == kind)].iloc[0]


def test_heldout_rate_of_large_groups_is_the_normal_tail():
    df = _healthy(1, 200_000, seed=11)
    report = threshold_study(df, ["x"], k=K, holdout=0.5, confidence=0.99)
    row = _row(report.false_alarms, "per-bin")
    assert row["n_healthy"] == row["n_healthy_heldout"] == 100_000
    assert row["false_alarm_ci_low_heldout"] <= TAIL <= row["false_alarm_ci_high_heldout"]
    # the interval is the binomial one of the counts (Clopper-Pearson), about +-30 % of the tail
    low, high = _clopper_pearson(int(row["n_false_alarms_heldout"]), 100_000, 0.99)
    assert (row["false_alarm_ci_low_heldout"], row["false_alarm_ci_high_heldout"]) == pytest.approx((low, high))
    assert high - low < 0.7 * TAIL


def test_in_sample_rate_of_small_groups_is_biased_low_and_the_heldout_one_is_not():
    # 2000 loads with 10 healthy records each: 5 set the level, 5 are held out
    df = _healthy(2000, 10, seed=12)
    report = threshold_study(df, ["x"], k=K, holdout=0.5, confidence=0.99)
    levels = report.levels[report.levels["bin"] != "all"]
    assert (levels["n_healthy"] == 5).all()
    row = _row(report.false_alarms, "per-bin")
    # in-sample: n = 5 <= k^2 + 1, no record can exceed its own mean + 3 std (Samuelson): 0 of 10000,
    # and even the upper 99 % bound is below the true tail 1 - Phi(3)
    assert row["n_healthy"] == 10_000 and row["n_false_alarms"] == 0
    assert row["false_alarm_ci_high"] < TAIL
    # held out: the prediction probability of a 5-record level, 20 times the large-sample tail
    predicted = float(stats.t.sf(K / np.sqrt(1 + 1 / 5), df=4))
    assert predicted > 15 * TAIL
    assert row["n_healthy_heldout"] == 10_000
    assert row["false_alarm_ci_low_heldout"] <= predicted <= row["false_alarm_ci_high_heldout"]
    assert row["false_alarm_ci_low_heldout"] > TAIL  # the small levels are not safe, and the held-out rate says so


def test_without_holdout_the_rates_are_in_sample_only():
    df = _healthy(2000, 10, seed=13)
    report = threshold_study(df, ["x"], k=K)
    assert report.heldout is None
    assert not any(c.endswith("_heldout") for c in report.false_alarms.columns)
    assert _row(report.false_alarms, "per-bin")["n_false_alarms"] == 0  # 10 <= k^2 + 1: none in-sample


def test_groups_do_not_straddle_and_each_load_is_split():
    df = _healthy(4, 60, seed=14, repeats=3)  # 20 groups of 3 repeats per load
    held = holdout_split(df, 0.25, seed=3)
    by_group = pd.Series(held).groupby(df["group_id"].to_numpy()).agg(["min", "max"])
    assert (by_group["min"] == by_group["max"]).all()  # a group is held out whole or not at all
    per_load = pd.Series(held).groupby(df["torque_nm"].to_numpy()).sum()
    assert (per_load == 15).all()  # 5 of the 20 groups of every load: 15 records
    assert np.array_equal(held, holdout_split(df, 0.25, seed=3))
    assert not np.array_equal(held, holdout_split(df, 0.25, seed=4))


def test_a_load_with_one_group_keeps_it_for_its_level():
    df = _healthy(2, 4, seed=15, repeats=4)  # one group per load
    assert not holdout_split(df, 0.5).any()


def test_faulty_records_are_never_held_out_and_rates_carry_both_counts():
    rng = np.random.default_rng(16)
    df = _healthy(2, 400, seed=16)
    faulty = pd.DataFrame(
        {"torque_nm": np.repeat([10.0, 20.0], 50), "fault_type": "spall", "x": rng.normal(5.0, 1.0, 100)}
    )
    faulty["group_id"] = [f"f{i}" for i in range(100)]
    df = pd.concat([df, faulty], ignore_index=True)
    report = threshold_study(df, ["x"], k=K, holdout=0.5, class_columns=("fault_type",))
    assert not report.heldout[df["fault_type"] == "spall"].any()
    rates = report.rates
    per_bin = rates[(rates["bin"] != "all") & (rates["level_kind"] == "per-bin")]
    assert (per_bin["n"] == 50).all() and (per_bin["n_healthy"] == 200).all()
    assert (per_bin["n_healthy_heldout"] == 200).all()
    # the held-out counts are those of the held-out healthy records against the same levels
    held = df[report.heldout]
    for row in per_bin.itertuples():
        x = held.loc[held["torque_nm"] == row.bin_low, "x"]
        assert row.n_false_alarms_heldout == int((x > row.level).sum())
    assert {"false_alarm_per_bin_heldout", "false_alarm_single_heldout"} <= set(report.gain.columns)
    # the same table as detection_rates / false_alarm_rates on the held-out part
    again = false_alarm_rates(held, report.levels)
    assert list(again["n_false_alarms"]) == list(report.false_alarms["n_false_alarms_heldout"])
    assert len(detection_rates(df[~report.heldout], report.levels)) > 0


@pytest.mark.parametrize("fraction", [0.0, 1.0, -0.2, 1.5, float("nan"), "half"])
def test_bad_fraction_is_refused(fraction):
    with pytest.raises(InputError, match="holdout"):
        threshold_study(_healthy(2, 20, seed=17), ["x"], holdout=fraction)


def test_unknown_group_column_is_refused():
    with pytest.raises(InputError, match="group"):
        holdout_split(_healthy(2, 20, seed=18), 0.5, group="grp")


def test_cli_holdout_fraction(tmp_path, monkeypatch):
    from click.testing import CliRunner

    from cmsim import cli as cli_module

    df = pd.concat([_healthy(3, 40, seed=19)], ignore_index=True)

    class FakeDataset:
        features = df

    monkeypatch.setattr("cmsim.engine.reader.load_dataset", lambda path: FakeDataset())
    runner = CliRunner()
    out = runner.invoke(cli_module.cli, ["thresholds", str(tmp_path), "--feature", "x", "--holdout-fraction", "0.5"])
    assert out.exit_code == 0, out.output
    assert "held out" in out.output and "in-sample" in out.output
    bad = cli_module.run(["thresholds", str(tmp_path), "--feature", "x", "--holdout-fraction", "1.5"])
    assert bad == 2
