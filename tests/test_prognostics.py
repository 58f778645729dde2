"""Prognostics: the health-indicator metrics on series of known value, the exponential degradation model
on a trend of known parameters, the alpha-lambda accuracy of a constructed case, and the command line."""

import json
import math
import re
import shutil

import numpy as np
import pandas as pd
import pytest

from cmsim.errors import InputError
from cmsim.studies.prognostics import (
    alpha_lambda_accuracy,
    fit_exponential,
    fit_healthy_level,
    health_indicator_metrics,
    monotonicity,
    prognosability,
    prognostics_study,
    rul_predictions,
    trendability,
)

# -- the metrics on hand-made series (Coble & Hines 2009, section 3) ---------------------------------------------


def test_monotonicity_of_known_series():
    assert monotonicity([[0, 1, 2, 3], [5, 6, 9, 10, 11]]) == 1.0  # strictly increasing
    assert monotonicity([[3, 2, 1], [9, 0]]) == 1.0  # strictly decreasing: the sign does not count
    assert monotonicity([[0, 1, 0, 1, 0], [1, 0, 1]]) == 0.0  # alternating: as many rises as falls
    # 3 rises, 1 fall over 4 steps: |3 - 1| / 4; a flat step counts neither: |1 - 0| / 2
    assert monotonicity([[0, 1, 2, 1, 3], [0, 0, 1]]) == pytest.approx((0.5 + 0.5) / 2)
    assert monotonicity([[0, 1, 2], [0, 1, 0]]) == pytest.approx(0.5)  # mean over units of 1 and 0


def test_prognosability_of_known_series():
    assert prognosability([[0.0, 0.4, 2.0], [0.5, 2.0], [1.0, 1.2, 1.5, 2.0]]) == 1.0  # one failure value
    # failure values 1 and 3 (sample std sqrt(2)), travels 1 and 3 (mean 2): exp(-sqrt(2) / 2)
    assert prognosability([[0.0, 1.0], [0.0, 1.0, 3.0]]) == pytest.approx(math.exp(-math.sqrt(2) / 2), rel=1e-12)
    assert prognosability([[1.0, 2.0, 1.0], [3.0, 0.0, 3.0]]) == 0.0  # ends where it starts: no travel


def test_trendability_of_known_series():
    t_a, t_b = np.linspace(0, 10, 11), np.linspace(3, 50, 30)
    # one shape against fractional life, other scales, offsets and lengths: every pair correlates 1
    a, b = 2.0 + (t_a / 10) ** 2, -5.0 + 7.0 * ((t_b - 3) / 47) ** 2
    assert trendability([a, b], [t_a, t_b]) == pytest.approx(1.0, abs=1e-3)  # b resampled onto 11 points
    assert trendability([a, -a], [t_a, t_a]) == pytest.approx(1.0, abs=1e-12)  # |r|: falling counts as rising
    x = np.linspace(0, 1, 21)
    # a line and a parabola symmetric about mid-life are uncorrelated: the minimum over the pairs is 0
    assert trendability([x, (x - 0.5) ** 2, x**3]) == pytest.approx(0.0, abs=1e-12)


def test_metrics_refuse_a_single_unit():
    with pytest.raises(InputError, match="at least two units"):
        monotonicity([[0, 1, 2]])


# -- a table of known exponential trends ---------------------------------------------------------------------------

PHI, THETA, BETA, THRESHOLD = 1.0, 0.02, 4e-3, 2.0  # h = PHI + theta exp(beta t + eps), failure at h = THRESHOLD
CYCLES_PER_HOUR = 3600.0 * 25.0  # a 25 Hz shaft


def unit_parameters(units, seed):
    """theta_u and beta_u of each unit: THETA and BETA spread by 20 % and 10 %."""
    rng = np.random.default_rng(seed + 1000)
    return [(THETA * (1 + 0.2 * rng.standard_normal()), BETA * (1 + 0.1 * rng.standard_normal())) for _ in range(units)]


def run_to_failure_table(units=5, inspections=25, repeats=2, noise=0.01, seed=1):
    """Units whose ``acc__HI`` rises as PHI + theta_u exp(beta_u t + eps) until it reaches THRESHOLD."""
    rng = np.random.default_rng(seed)
    rows = []
    for u, (theta, beta) in enumerate(unit_parameters(units, seed)):
        end = math.log((THRESHOLD - PHI) / theta) / beta  # the life [h] at which the trend reaches THRESHOLD
        for i, t in enumerate(np.linspace(0.0, end, inspections)):
            for r in range(repeats):
                h = PHI + theta * math.exp(beta * t + noise * rng.standard_normal())
                rows.append(
                    {
                        "unit_id": u,
                        "inspection": i,
                        "repeat": r,
                        "life_hours": t,
                        "life_cycles": t * CYCLES_PER_HOUR,
                        "fault_size": 1e-3 * t / end,
                        "fault_size_unit": "m",
                        "rul_hours": end - t,
                        "rul_cycles": (end - t) * CYCLES_PER_HOUR,
                        "failed": i == inspections - 1,
                        "fault_type": "outer_race_defect",
                        "torque_nm": 40.0,
                        "acc__HI": h,
                        "acc__LOW": -h,  # falls toward failure
                        "acc__NOISE": rng.normal(1.0, 0.1),
                        "acc__FLAT": 3.0,
                    }
                )
    return pd.DataFrame(rows)


def test_metrics_rank_the_trend_first_and_flag_the_constant_feature():
    m = health_indicator_metrics(run_to_failure_table()).set_index("feature")
    hi = m.loc["acc__HI"]
    assert hi["monotonicity"] == 1.0 and hi["trendability"] > 0.99 and hi["prognosability"] > 0.9
    assert m.loc["acc__LOW", ["monotonicity", "trendability", "prognosability"]].tolist() == pytest.approx(
        hi[["monotonicity", "trendability", "prognosability"]].tolist(), rel=1e-12
    )
    assert (m.loc["acc__LOW", "direction"], hi["direction"]) == (-1, 1)
    assert m.loc["acc__NOISE", "fitness"] < 1.5 < hi["fitness"]
    assert m.loc["acc__FLAT", "constant"] and np.isnan(m.loc["acc__FLAT", "fitness"])
    assert m.index[-1] == "acc__FLAT"


def test_exponential_fit_recovers_the_parameters():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 800.0, 40)
    h = PHI + THETA * np.exp(BETA * t + 0.01 * rng.standard_normal(t.size))
    fit = fit_exponential(t, h, PHI)
    assert fit.beta == pytest.approx(BETA, rel=0.01) and fit.theta == pytest.approx(THETA, rel=0.02)
    assert fit.sigma == pytest.approx(0.01, rel=0.3)
    assert fit_healthy_level(t, h) == pytest.approx(PHI, abs=0.01 * THETA * math.exp(BETA * 800.0))


def test_time_to_threshold_of_a_known_curve():
    from cmsim.studies.prognostics import ExponentialFit

    curve = ExponentialFit(phi=1.0, theta=2.0, beta=0.1, sigma=0.0, n=3)  # 1 + 2 exp(0.1 t) = 1 + 2e at t = 10
    assert curve.rul(4.0, 1.0 + 2.0 * math.e) == pytest.approx(6.0, rel=1e-12)
    assert curve.rul(12.0, 1.0 + 2.0 * math.e) == 0.0  # past the threshold already
    assert ExponentialFit(1.0, 2.0, -0.1, 0.0, 3).rul(4.0, 10.0) == math.inf  # a falling fit never gets there


def test_rul_model_recovers_beta_and_its_error_shrinks_toward_failure():
    table = run_to_failure_table()
    result = rul_predictions(table, "acc__HI", alpha=0.2)
    rows = result.table
    last = rows[rows["true_rul"] > 0].groupby("unit_id").tail(1)
    betas = [beta for _, beta in unit_parameters(5, 1)]  # the parameters the table was drawn with
    for _, row in last.iterrows():
        assert row["beta"] == pytest.approx(betas[row["unit_id"]], rel=0.02)
    made = rows[rows["predicted_rul"].notna() & (rows["true_rul"] > 0)].copy()
    made["third"] = made.groupby("unit_id").cumcount() * 3 // made.groupby("unit_id")["life"].transform("size")
    by_third = made.groupby("third")["error"].apply(lambda e: float(np.mean(np.abs(e))))
    assert by_third[2] < by_third[1] < by_third[0]
    assert np.isfinite(result.rmse) and result.n_predictions == len(made)
    assert result.rmse < 0.02 * table["rul_hours"].max()  # 1109 h lives
    assert result.alpha_lambda[0.5] == 1.0 and result.alpha_lambda[0.75] >= 0.8


def test_a_falling_feature_gives_the_rising_feature_s_predictions():
    table = run_to_failure_table()
    up, down = rul_predictions(table, "acc__HI"), rul_predictions(table, "acc__LOW")
    assert down.direction == -1
    np.testing.assert_allclose(down.table["predicted_rul"], up.table["predicted_rul"], rtol=1e-9)


def test_life_in_cycles_scales_the_rul():
    table = run_to_failure_table()
    hours, cycles = rul_predictions(table, "acc__HI"), rul_predictions(table, "acc__HI", life="life_cycles")
    assert cycles.rmse == pytest.approx(hours.rmse * CYCLES_PER_HOUR, rel=1e-6)
    assert cycles.alpha_lambda == hours.alpha_lambda


def test_alpha_lambda_accuracy_of_a_constructed_case():
    # unit 0: life 0..10, first prediction at 2, t_EoL = 10; lambda 0.5 -> t = 6 (prediction there);
    # lambda 0.75 -> t = 8. Unit 1: first prediction at 0, lambda 0.5 -> t = 5: the latest at or before is t = 4.
    rows = [
        (0, 0.0, 10.0, np.nan),
        (0, 2.0, 8.0, 20.0),  # outside
        (0, 6.0, 4.0, 4.7),  # within 20 %
        (0, 8.0, 2.0, 1.5),  # outside (1.6 .. 2.4)
        (0, 10.0, 0.0, 0.0),
        (1, 0.0, 10.0, 10.0),
        (1, 4.0, 6.0, 7.5),  # outside (4.8 .. 7.2)
        (1, 7.0, 3.0, 3.1),  # within
        (1, 10.0, 0.0, 0.0),
    ]
    table = pd.DataFrame(rows, columns=["unit_id", "life", "true_rul", "predicted_rul"])
    got = alpha_lambda_accuracy(table, alpha=0.2, lambdas=(0.0, 0.5, 0.75))
    assert got == {0.0: 0.5, 0.5: 0.5, 0.75: 0.5}  # lambda 0: unit 1 within, unit 0 not; 0.75: unit 1 at t = 7
    assert alpha_lambda_accuracy(table, alpha=0.3, lambdas=(0.5,)) == {0.5: 1.0}  # 7.5 within 4.2 .. 7.8
    with pytest.raises(InputError, match="--alpha"):
        alpha_lambda_accuracy(table, alpha=1.5)


@pytest.mark.parametrize(
    "change, columns, word",
    [
        (lambda t: t.drop(columns=["life_hours", "life_cycles", "rul_hours", "rul_cycles"]), None, "run-to-failure"),
        (lambda t: t.assign(unit_id=7), None, "one unit (unit 7)"),
        (lambda t: t, ["acc__HJ"], "did you mean 'acc__HI'"),
        (lambda t: t, ["acc__FLAT"], "constant over life"),
        (lambda t: t.assign(failed=False), None, "reach failure"),
    ],
)
def test_bad_tables_are_refused_in_one_line(change, columns, word):
    with pytest.raises(InputError, match=re.escape(word)) as info:
        prognostics_study(change(run_to_failure_table(units=3, inspections=6)), columns)
    assert "\n" not in str(info.value)


# -- the command line on a dataset directory ------------------------------------------------------------------------

pytest_slow = pytest.mark.slow  # a generated dataset and the command line in fresh processes

INSPECTIONS, REPEATS = 5, 2


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    from cmsim.engine.runner import generate
    from cmsim.engine.scenario import scenario_from_mapping

    out = tmp_path_factory.mktemp("prog") / "plain"
    s = scenario_from_mapping(
        {
            "name": "rtf",
            "seed": 4,
            "record": {"duration_s": 0.03, "settle_s": 0.01, "channels": ["housing_accel", "tacho"]},
            "sweep": {"torque_nm": [40.0], "speed_rpm": [1000.0], "repeats": 3 * INSPECTIONS * REPEATS},
            "split": {"method": "none"},
            "faults": [{"type": "healthy"}],
        }
    )
    generate(s, out, workers=1, progress=False)
    return out


def as_run_to_failure(source, target, units=3):
    """A copy of the dataset ``source`` whose records are ``units`` units x INSPECTIONS x REPEATS of a
    run-to-failure table (labels in cases.parquet and features.parquet, the manifest's hashes updated)."""
    import hashlib

    import pyarrow as pa
    import pyarrow.parquet as pq

    from cmsim.io.card import write_card

    shutil.copytree(source, target)
    cases, features = pd.read_parquet(target / "cases.parquet"), pd.read_parquet(target / "features.parquet")
    ids = sorted(cases["record_id"])
    synthetic = run_to_failure_table(units=3, inspections=INSPECTIONS, repeats=REPEATS, seed=5)
    assert len(synthetic) == len(ids)
    synthetic["unit_id"] = synthetic["unit_id"] % units
    synthetic["record_id"] = ids
    labels = ["unit_id", "inspection", "repeat", "life_hours", "life_cycles", "fault_size", "fault_size_unit"]
    labels += ["rul_hours", "rul_cycles", "failed"]
    rename = {"acc__HI": "accel_1b1_m_s2__FM4", "acc__FLAT": "accel_1b1_m_s2__Kurtosis"}
    manifest = json.loads((target / "manifest.json").read_text())
    for name, frame, columns in (
        ("cases.parquet", cases, labels),
        ("features.parquet", features, labels + list(rename)),
    ):
        merged = frame.drop(columns=[c for c in labels if c in frame] + list(rename.values()), errors="ignore")
        merged = merged.merge(synthetic[["record_id", *columns]], on="record_id").rename(columns=rename)
        pq.write_table(pa.Table.from_pandas(merged, preserve_index=False), target / name)
        data = (target / name).read_bytes()
        manifest["files"][name] = {"rows": len(merged), "sha256": hashlib.sha256(data).hexdigest()}
    (target / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True))
    write_card(target, manifest, pd.read_parquet(target / "features.parquet"))  # its split files follow
    return target


@pytest.fixture(scope="module")
def dataset(generated, tmp_path_factory):
    return as_run_to_failure(generated, tmp_path_factory.mktemp("prog") / "rtf")


@pytest_slow
def test_cli_ranks_features_and_reports_the_rul_model(dataset, tmp_path):
    from cli_helpers import cmsim

    out = cmsim("prognostics", str(dataset), "-o", str(tmp_path / "report"))
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert "features over 3 units run to failure (life_hours)" in lines[0]
    assert lines[1].split()[0] == "accel_1b1_m_s2__FM4" and "monotonicity 1.000" in lines[1]
    assert any(line.startswith("RUL model") and "on accel_1b1_m_s2__FM4: RMSE" in line for line in lines)
    assert "1 feature constant over life left out" in out.stdout
    metrics = pd.read_parquet(tmp_path / "report" / "metrics.parquet")
    rul = pd.read_parquet(tmp_path / "report" / "rul.parquet")
    assert metrics["feature"].iloc[0] == "accel_1b1_m_s2__FM4"
    assert len(rul) == 3 * INSPECTIONS and set(rul["unit_id"]) == {0, 1, 2}
    for name in ("trajectories.png", "rul.png"):
        assert (tmp_path / "report" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = cmsim("prognostics", str(dataset), "--json", "--life", "life_cycles", "-o", str(tmp_path / "report"))
    assert again.returncode == 0, again.stderr  # a report cmsim wrote is replaced
    result = json.loads(again.stdout)
    assert result["rul"]["feature"] == "accel_1b1_m_s2__FM4" and result["life"] == "life_cycles"
    assert set(result["rul"]["alpha_lambda"]) == {"0.25", "0.5", "0.75"}


@pytest_slow
@pytest.mark.parametrize(
    "args, word",
    [
        (["--feature", "accel_1b1_m_s2__FM5"], "did you mean 'accel_1b1_m_s2__FM4'"),
        (["--feature", "accel_1b1_m_s2__Kurtosis"], "constant over life"),
        (["--alpha", "2"], "--alpha"),
        (["-o", "INSIDE"], "inside the dataset directory"),
    ],
)
def test_cli_refuses_bad_input_in_one_line(dataset, args, word):
    from cli_helpers import cmsim

    args = [str(dataset / "report") if a == "INSIDE" else a for a in args]
    out = cmsim("prognostics", str(dataset), *args)
    assert out.returncode == 2 and word in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert not (dataset / "report").exists()


@pytest_slow
def test_cli_refuses_a_dataset_without_life_or_with_one_unit(generated, tmp_path):
    from cli_helpers import cmsim

    out = cmsim("prognostics", str(generated))
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
    assert "the dataset is not a run-to-failure dataset: no life_hours" in out.stderr
    single = as_run_to_failure(generated, tmp_path / "single", units=1)
    out = cmsim("prognostics", str(single))
    assert out.returncode == 2 and "one unit" in out.stderr and len(out.stderr.strip().splitlines()) == 1
