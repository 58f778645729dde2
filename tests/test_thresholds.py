"""Alarm levels, detection rates and the threshold study, against distributions with known answers.

Healthy records are Gaussian per torque bin with mean 1 + 0.1 * torque and
sigma 0.2 (seeded), so the true levels are mu + k sigma and the Gaussian
quantile, the true false-alarm rate of mu + 3 sigma is 1 - Phi(3), and a
faulty population shifted by delta is detected with 1 - Phi((L - mu - delta)/sigma).
Tolerances are 4 standard errors of the quantity checked.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest
from scipy import optimize, stats

from cmsim.errors import InputError
from cmsim.thresholds import (
    LEVEL_COLUMNS,
    RATE_COLUMNS,
    ThresholdReport,
    alarm_levels,
    default_features,
    detection_rates,
    extreme_level,
    level_gain,
    percentile_level,
    plot_detection_heatmap,
    plot_feature_levels,
    plot_harmonics_vs_load,
    sigma_level,
    threshold_study,
)

TORQUES = np.array([0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
SIGMA = 0.2
SHIFT = 0.8  # faulty mean - healthy mean, 4 sigma
FEATURE = "accel_1b1_m_s2__GMF2"


def mu(torque):
    return 1.0 + 0.1 * np.asarray(torque, dtype=float)


def table(n_healthy=4000, n_faulty=1000, seed=0, torques=TORQUES, shift=SHIFT):
    """Healthy and faulty records at each torque, one Gaussian feature."""
    rng = np.random.default_rng(seed)
    th = np.repeat(torques, n_healthy)
    tf = np.repeat(torques, n_faulty)
    healthy = pd.DataFrame(
        {"fault_type": "healthy", "fault_location": "none", "torque_nm": th, FEATURE: rng.normal(mu(th), SIGMA)}
    )
    faulty = pd.DataFrame(
        {
            "fault_type": "tooth_crack",
            "fault_location": "gear1",
            "torque_nm": tf,
            FEATURE: rng.normal(mu(tf) + shift, SIGMA),
        }
    )
    return pd.concat([healthy, faulty], ignore_index=True)


@pytest.fixture(scope="module")
def big():
    return table()


def binned(levels):
    return levels[levels["bin"] != "all"].reset_index(drop=True)


# --- levels against the known distributions -----------------------------------------------------------------------


def test_sigma_level_is_mu_plus_k_sigma_within_its_standard_error(big):
    k = 3.0
    lv = alarm_levels(big, [FEATURE], method="sigma", k=k)
    assert list(lv.columns) == list(LEVEL_COLUMNS)
    assert list(lv["bin"]) == ["0", "2", "4", "6", "8", "10", "all"]
    b = binned(lv)
    assert (b["n_healthy"] == 4000).all() and (b["status"] == "ok").all() and (lv["method"] == "sigma").all()
    n = 4000
    se = SIGMA * math.sqrt(1 / n + k**2 / (2 * (n - 1)))  # sd of mean + k s for normal data, ~0.0069
    np.testing.assert_allclose(b["level"], mu(TORQUES) + k * SIGMA, atol=4 * se)
    np.testing.assert_allclose(b["bin_low"], TORQUES)
    np.testing.assert_allclose(b["bin_high"], TORQUES)
    assert (b["level_ci_low"] < b["level"]).all() and (b["level"] < b["level_ci_high"]).all()
    # the exact interval is close to level +/- z * se for large n
    z = stats.norm.ppf(0.95)
    np.testing.assert_allclose(b["level_ci_high"] - b["level_ci_low"], 2 * z * se, rtol=0.05)


def test_sigma_interval_matches_published_tolerance_factor():
    # The tabulated one-sided normal tolerance factor for n = 10, 99 % coverage, 95 % confidence is 3.981
    # (tables of one-sided normal tolerance factors; method in the NIST/SEMATECH e-Handbook, 7.2.6.3).
    # With k = z_0.99 the upper 95 % bound of mu + k sigma (two-sided 90 % interval) is mean + 3.981 s.
    x = np.random.default_rng(3).normal(size=10)
    est = sigma_level(x, k=stats.norm.ppf(0.99), confidence=0.90)
    factor = (est.ci_high - x.mean()) / x.std(ddof=1)
    assert factor == pytest.approx(3.981, abs=2e-3)


def test_percentile_level_is_the_gaussian_quantile_within_the_order_statistic_interval(big):
    p = 99.5
    lv = alarm_levels(big, [FEATURE], method="percentile", percentile=p, confidence=0.999)
    b = binned(lv)
    truth = stats.norm.ppf(p / 100, mu(TORQUES), SIGMA)
    assert (b["level_ci_low"] <= truth).all() and (truth <= b["level_ci_high"]).all()
    # asymptotic sd of a sample quantile: sqrt(p (1 - p) / n) / f(xi_p)
    se = math.sqrt(0.995 * 0.005 / 4000) / stats.norm.pdf(stats.norm.ppf(0.995), scale=SIGMA)
    np.testing.assert_allclose(b["level"], truth, atol=4 * se)
    assert (lv["method"] == "percentile").all()


def test_percentile_interval_is_distribution_free_order_statistics():
    x = np.arange(1.0, 60.0)  # X(i) = i, n = 59
    # Wilks: the largest of 59 records bounds the 95th percentile from above with 95 % confidence
    # (1 - 0.95**59 = 0.9515), so the upper end of the two-sided 90 % interval is X(59).
    assert percentile_level(x, 95.0, confidence=0.90).ci_high == 59.0
    # the textbook interval for the median of n = 20 at 95 %: [X(6), X(15)] (coverage 0.9586)
    est = percentile_level(np.arange(1.0, 21.0), 50.0, confidence=0.95)
    assert (est.ci_low, est.ci_high) == (6.0, 15.0) and "coverage 0.959" in est.detail
    # too few records to bound the 99.5 % quantile from above: an infinite side, not a made-up one
    small = percentile_level(np.arange(10.0), 99.5)
    assert small.ci_high == math.inf and small.ci_low == 9.0


@pytest.mark.parametrize("parent", ["gumbel", "normal"])
def test_extreme_level_is_the_parent_quantile_within_its_interval(parent):
    rng = np.random.default_rng(11)
    if parent == "gumbel":  # max-stable: the block-maximum model is exact
        x, truth = rng.gumbel(2.0, 0.3, 5000), stats.gumbel_r.ppf(0.995, 2.0, 0.3)
    else:
        x, truth = rng.normal(1.0, SIGMA, 5000), stats.norm.ppf(0.995, 1.0, SIGMA)
    est = extreme_level(x, 99.5, confidence=0.999)
    assert est.ci_low <= truth <= est.ci_high
    assert est.level == pytest.approx(truth, rel=0.05)
    assert "GEV" in est.detail


def test_extreme_method_in_the_table(big):
    lv = alarm_levels(big, [FEATURE], method="extreme", percentile=99.5, confidence=0.999)
    b = binned(lv)
    truth = stats.norm.ppf(0.995, mu(TORQUES), SIGMA)
    assert (b["status"] == "ok").all() and (lv["method"] == "extreme").all()
    assert (b["level_ci_low"] <= truth).all() and (truth <= b["level_ci_high"]).all()


# --- rates against the known distributions ------------------------------------------------------------------------


def true_levels(levels, level):
    """The levels table with its levels replaced by known values (per bin, then the single one)."""
    out = levels.copy()
    out["level"] = level
    return out


def test_false_alarm_and_detection_rates_at_the_true_mu_plus_3_sigma(big):
    lv = alarm_levels(big, [FEATURE])
    exact = true_levels(lv, np.append(mu(TORQUES) + 3 * SIGMA, np.nan))
    rates = detection_rates(big, exact)
    per = rates[(rates["level_kind"] == "per-bin") & (rates["bin"] != "all")]
    assert len(per) == len(TORQUES)
    pooled = rates[(rates["level_kind"] == "per-bin") & (rates["bin"] == "all")].iloc[0]
    fa_true = 1 - stats.norm.cdf(3.0)  # 0.00135
    n_h = 6 * 4000
    assert pooled["false_alarm_rate"] == pytest.approx(fa_true, abs=4 * math.sqrt(fa_true * (1 - fa_true) / n_h))
    det_true = 1 - stats.norm.cdf((3 * SIGMA - SHIFT) / SIGMA)  # Phi(1) = 0.841
    se = math.sqrt(det_true * (1 - det_true) / 1000)
    np.testing.assert_allclose(per["detection_rate"], det_true, atol=4 * se)
    assert pooled["detection_rate"] == pytest.approx(det_true, abs=4 * se / math.sqrt(6))
    assert (per["detection_ci_low"] <= per["detection_rate"]).all()
    assert (per["detection_rate"] <= per["detection_ci_high"]).all()
    # the single level is NaN here: its rows report NaN rates, not zeros
    single = rates[rates["level_kind"] == "single"]
    assert single["detection_rate"].isna().all() and single["n_detected"].isna().all()


def test_rates_with_estimated_levels_follow_the_gaussian_tail(big):
    lv = alarm_levels(big, [FEATURE], method="sigma", k=3.0)
    rates = detection_rates(big, lv)
    per = rates[(rates["level_kind"] == "per-bin") & (rates["bin"] != "all")].reset_index(drop=True)
    level = binned(lv)["level"].to_numpy()
    # detection of an independent faulty sample given the estimated level: exact binomial
    det = 1 - stats.norm.cdf((level - mu(TORQUES) - SHIFT) / SIGMA)
    assert np.all(np.abs(per["detection_rate"] - det) <= 4 * np.sqrt(det * (1 - det) / 1000))
    # false alarms of mean + 3 s: 1 - Phi(3) plus the level's own sampling error
    pooled = rates[(rates["level_kind"] == "per-bin") & (rates["bin"] == "all")].iloc[0]
    fa = 1 - stats.norm.cdf(3.0)
    se_binomial = math.sqrt(fa * (1 - fa) / 24000)
    se_level = stats.norm.pdf(3.0) * math.sqrt((1 + 9 / 2) / 4000) / math.sqrt(6)
    assert pooled["false_alarm_rate"] == pytest.approx(fa, abs=4 * math.hypot(se_binomial, se_level))


def test_per_bin_levels_beat_the_single_level_at_equal_false_alarms(big):
    p = 0.995
    lv = alarm_levels(big, [FEATURE], method="percentile", percentile=100 * p)
    gain = level_gain(detection_rates(big, lv)).iloc[0]
    # analytic: per bin the level is the bin's quantile; the single level is the quantile of the mixture
    z = stats.norm.ppf(p)
    per_det = 1 - stats.norm.cdf(z - SHIFT / SIGMA)  # 0.923
    single = optimize.brentq(lambda x: stats.norm.cdf((x - mu(TORQUES)) / SIGMA).mean() - p, 0.0, 5.0)
    single_det = (1 - stats.norm.cdf((single - mu(TORQUES) - SHIFT) / SIGMA)).mean()  # 0.432
    n = 6 * 1000
    # tolerance: binomial se of the rate and the level's sampling error (sample-quantile se
    # sqrt(p (1 - p) / n) / f(xi_p)) times the slope of the detection rate in the level
    se_level_bin = math.sqrt(p * (1 - p) / 4000) / (stats.norm.pdf(z) / SIGMA)
    se_per = math.hypot(
        math.sqrt(per_det * (1 - per_det) / n), stats.norm.pdf(z - SHIFT / SIGMA) / SIGMA * se_level_bin / math.sqrt(6)
    )
    f_mix = (stats.norm.pdf((single - mu(TORQUES)) / SIGMA) / SIGMA).mean()
    slope = (stats.norm.pdf((single - mu(TORQUES) - SHIFT) / SIGMA) / SIGMA).mean()
    se_single = math.hypot(math.sqrt(single_det * (1 - single_det) / n), slope * math.sqrt(p * (1 - p) / 24000) / f_mix)
    assert gain["detection_per_bin"] == pytest.approx(per_det, abs=4 * se_per)
    assert gain["detection_single"] == pytest.approx(single_det, abs=4 * se_single)
    assert gain["gain"] == pytest.approx(per_det - single_det, abs=4 * math.hypot(se_per, se_single))
    assert gain["gain"] > 0.45
    assert gain["n"] == n and gain["n_bins"] == 6
    # equal false alarms: both are the in-sample 0.5 % of the healthy records (20 of 4000 in each bin,
    # 120 of 24000 pooled, to one record per level: the level sits between two order statistics)
    assert gain["false_alarm_per_bin"] <= gain["false_alarm_single"] + 6 / 24000
    assert gain["false_alarm_per_bin"] == pytest.approx(1 - p, abs=6 / 24000)
    assert gain["false_alarm_single"] == pytest.approx(1 - p, abs=1 / 24000)


def test_single_sigma_level_sits_at_the_top_of_the_pooled_distribution(big):
    lv = alarm_levels(big, [FEATURE], method="sigma", k=3.0)
    single = lv.loc[lv["bin"] == "all", "level"].iloc[0]
    pooled_std = math.sqrt(SIGMA**2 + mu(TORQUES).var())  # mixture of the six bins
    se = pooled_std * math.sqrt((1 + 4.5) / 24000)
    assert single == pytest.approx(mu(TORQUES).mean() + 3 * pooled_std, abs=4 * se)
    gain = level_gain(detection_rates(big, lv)).iloc[0]
    # rates given the estimated single level: binomial errors only (the faulty records are independent of it;
    # the healthy ones are not, which adds the level's error times the slope of the false-alarm rate)
    det_single = (1 - stats.norm.cdf((single - mu(TORQUES) - SHIFT) / SIGMA)).mean()  # 0.19
    fa_single = (1 - stats.norm.cdf((single - mu(TORQUES)) / SIGMA)).mean()  # 8e-5
    fa_slope = (stats.norm.pdf((single - mu(TORQUES)) / SIGMA) / SIGMA).mean()
    assert gain["detection_single"] == pytest.approx(
        det_single, abs=4 * math.sqrt(det_single * (1 - det_single) / 6000)
    )
    assert gain["false_alarm_single"] == pytest.approx(
        fa_single, abs=4 * math.hypot(math.sqrt(fa_single / 24000), fa_slope * se)
    )
    assert gain["false_alarm_single"] < gain["false_alarm_per_bin"]  # the single sigma level is also more cautious
    assert gain["gain"] > 0.4


# --- intervals -----------------------------------------------------------------------------------------------------


def one_bin(n, seed, kind="normal"):
    rng = np.random.default_rng(seed)
    x = rng.normal(1.0, SIGMA, n) if kind == "normal" else rng.gumbel(2.0, 0.3, n)
    return pd.DataFrame({"fault_type": "healthy", "torque_nm": 5.0, FEATURE: x})


def width(n, seed, **kw):
    row = alarm_levels(one_bin(n, seed, kw.pop("kind", "normal")), [FEATURE], **kw).iloc[0]
    return row["level_ci_high"] - row["level_ci_low"]


@pytest.mark.parametrize("method, sizes", [("sigma", (250, 1000, 4000, 16000)), ("percentile", (2000, 8000, 32000))])
def test_intervals_shrink_like_one_over_sqrt_n(method, sizes):
    widths = [np.mean([width(n, s, method=method) for s in range(5)]) for n in sizes]
    ratios = np.array(widths[:-1]) / np.array(widths[1:])  # 4x the records: half the width
    assert np.all(ratios > 1.6) and np.all(ratios < 2.6), ratios


@pytest.mark.slow
def test_extreme_interval_shrinks_with_n():
    w = [np.mean([width(n, s, method="extreme", kind="gumbel") for s in range(5)]) for n in (1000, 16000)]
    assert w[0] / w[1] > 2.5  # 16x the records, about 4x narrower


@pytest.mark.parametrize(
    "method, n, kind, truth",
    [
        ("sigma", 200, "normal", 1.0 + 3 * SIGMA),
        ("percentile", 2000, "normal", stats.norm.ppf(0.995, 1.0, SIGMA)),
        pytest.param("extreme", 2000, "gumbel", stats.gumbel_r.ppf(0.995, 2.0, 0.3), marks=pytest.mark.slow),
    ],
)
def test_90_percent_intervals_cover_the_true_level(method, n, kind, truth):
    hits = 0
    for seed in range(50):
        row = alarm_levels(one_bin(n, 100 + seed, kind), [FEATURE], method=method, confidence=0.9).iloc[0]
        hits += row["level_ci_low"] <= truth <= row["level_ci_high"]
    assert hits >= 40, hits


# --- bins -----------------------------------------------------------------------------------------------------------


def test_bin_with_too_few_healthy_records_is_reported_not_filled():
    df = table(n_healthy=50, n_faulty=20, torques=np.array([0.0, 2.0, 4.0]))
    few = df[(df["torque_nm"] == 4.0) & (df["fault_type"] == "healthy")].index[3:]
    df = df.drop(index=few)  # 3 healthy records left at 4 N m
    extra = pd.DataFrame(
        {"fault_type": "tooth_crack", "fault_location": "gear1", "torque_nm": 6.0, FEATURE: [2.0, 2.1]}
    )  # faulty only
    df = pd.concat([df, extra], ignore_index=True)
    lv = alarm_levels(df, [FEATURE], min_records=5)
    by_bin = lv.set_index("bin")
    assert list(lv["bin"]) == ["0", "2", "4", "6", "all"]
    for b, n in (("4", 3), ("6", 0)):
        assert by_bin.loc[b, "status"] == "too few healthy records"
        assert by_bin.loc[b, "n_healthy"] == n
        assert np.isnan(by_bin.loc[b, ["level", "level_ci_low", "level_ci_high"]].astype(float)).all()
    assert (by_bin.loc[["0", "2", "all"], "status"] == "ok").all()
    rates = detection_rates(df, lv)
    r = rates[(rates["level_kind"] == "per-bin")].set_index("bin")
    assert r.loc["4", "status"] == "too few healthy records" and np.isnan(r.loc["4", "detection_rate"])
    assert r.loc["6", "n"] == 2 and np.isnan(r.loc["6", "detection_rate"])
    gain = level_gain(rates).iloc[0]
    assert gain["n_bins"] == 2 and gain["n"] == 40  # only the bins with a level are compared
    assert r.loc["all", "n"] == 40


def test_no_bin_with_enough_healthy_records_raises():
    df = pd.DataFrame(
        {"fault_type": ["healthy", "healthy", "crack"], "torque_nm": [1.0, 2.0, 1.0], FEATURE: [1.0, 1.1, 2.0]}
    )
    with pytest.raises(InputError) as err:
        alarm_levels(df, [FEATURE], min_records=5)
    assert err.value.field == "min_records"


def test_range_bins_and_nan_values():
    df = table(n_healthy=100, n_faulty=10)
    df.loc[0, FEATURE] = np.nan  # a healthy record at 0 N m without a value
    lv = alarm_levels(df, [FEATURE], bins=[0, 5, 10], method="percentile", percentile=90)
    assert list(lv["bin"]) == ["[0, 5)", "[5, 10]", "all"]
    assert list(lv["bin_kind"]) == ["range", "range", "all"]
    assert list(lv["n_healthy"]) == [299, 300, 599]  # 0, 2, 4 | 6, 8, 10 (closed on the right)
    np.testing.assert_allclose(lv["bin_low"][:2], [0, 5])
    np.testing.assert_allclose(lv["bin_high"][:2], [5, 10])
    healthy = df[(df["fault_type"] == "healthy") & (df["torque_nm"] >= 5)][FEATURE]
    xs = np.sort(healthy)  # rank p (n + 1) = 270.9: 0.1 X(270) + 0.9 X(271)
    assert lv["level"][1] == pytest.approx(0.1 * xs[270 - 1] + 0.9 * xs[271 - 1])
    rates = detection_rates(df, lv)
    r = rates[rates["level_kind"] == "per-bin"].set_index("bin")
    assert r.loc["[5, 10]", "n"] == 30 and r.loc["[5, 10]", "n_healthy"] == 300


def test_pooled_only_and_no_faulty_records():
    df = table(n_healthy=200, n_faulty=0)
    lv = alarm_levels(df, FEATURE, by=None)
    assert list(lv["bin"]) == ["all"] and lv["n_healthy"][0] == 1200
    rates = detection_rates(df, lv)
    assert len(rates) == 0 and set(RATE_COLUMNS) <= set(rates.columns)
    assert len(level_gain(rates)) == 0


def test_classes_with_missing_severity_are_unknown():
    df = table(n_healthy=100, n_faulty=20)
    faulty = df.index[df["fault_type"] != "healthy"]
    df["severity_class"] = None
    df.loc[faulty[::2], "severity_class"] = "early"
    rates = detection_rates(df, alarm_levels(df, [FEATURE]))
    assert set(rates["severity_class"]) == {"early", "unknown"}
    assert set(rates["fault_class"]) == {"tooth_crack / gear1 / early", "tooth_crack / gear1 / unknown"}
    one = rates[(rates["bin"] == "all") & (rates["level_kind"] == "single")]
    assert one["n"].sum() == len(faulty)


# --- bad input ------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, field, text",
    [
        ({"features": ["accel_1b1_m_s2__GMF3"]}, "features", "did you mean 'accel_1b1_m_s2__GMF2'"),
        ({"features": []}, "features", "no feature"),
        ({"features": ["fault_type"]}, "features", "not numeric"),
        ({"by": "torque"}, "by", "did you mean 'torque_nm'"),
        ({"by": "fault_location"}, "by", "not numeric"),
        ({"method": "sigm"}, "method", "did you mean 'sigma'"),
        ({"k": 0}, "k", "> 0"),
        ({"k": -1.0}, "k", "> 0"),
        ({"k": float("nan")}, "k", "finite"),
        ({"percentile": 50}, "percentile", "> 50 and < 100"),
        ({"percentile": 100}, "percentile", "> 50 and < 100"),
        ({"percentile": 30.0}, "percentile", "> 50"),
        ({"min_records": 1}, "min_records", ">= 2"),
        ({"confidence": 1.0}, "confidence", "< 1"),
        ({"bins": [0, 5, 5]}, "bins", "increasing"),
        ({"bins": [3]}, "bins", ">= 2"),
        ({"healthy": "normal"}, "healthy", "no record"),
        ({"label": "fault"}, "label", "did you mean 'fault_type'"),
    ],
)
def test_bad_input_names_the_field(kwargs, field, text):
    df = table(n_healthy=20, n_faulty=5)
    args = {"features": [FEATURE]}
    args.update(kwargs)
    with pytest.raises(InputError) as err:
        alarm_levels(df, args.pop("features"), **args)
    assert err.value.field == field
    message = str(err.value)
    assert message.startswith(f"{field}: ") and text in message and "\n" not in message


def test_no_healthy_records():
    df = table(n_healthy=0, n_faulty=5)
    with pytest.raises(InputError, match="^healthy: no record has fault_type == 'healthy'"):
        alarm_levels(df, [FEATURE])


def test_bad_input_of_rates_and_figures(tmp_path):
    df = table(n_healthy=20, n_faulty=5)
    lv = alarm_levels(df, [FEATURE])
    with pytest.raises(InputError) as err:
        detection_rates(df, lv.drop(columns="level"))
    assert err.value.field == "levels" and "level" in str(err.value)
    with pytest.raises(InputError) as err:
        detection_rates(df.drop(columns=FEATURE), lv)
    assert err.value.field == "levels.feature"
    with pytest.raises(InputError) as err:
        plot_feature_levels(df, lv, FEATURE, tmp_path / "x.jpg")
    assert err.value.field == "path"
    with pytest.raises(InputError) as err:
        plot_feature_levels(df, lv, FEATURE, tmp_path / "x.png", by="speed_rpm")
    assert err.value.field == "by"
    with pytest.raises(InputError) as err:
        alarm_levels([1, 2], [FEATURE])
    assert err.value.field == "df"
    with pytest.raises(InputError) as err:
        threshold_study(df, [FEATURE], out_dir=tmp_path / "x.jpg", k=-2)
    assert err.value.field == "k"


# --- the study and its files ----------------------------------------------------------------------------------------


def study_table():
    rng = np.random.default_rng(5)
    df = table(n_healthy=60, n_faulty=15, seed=5)
    n = len(df)
    t = df["torque_nm"].to_numpy()
    for order in (1, 3):
        df[f"accel_1b1_m_s2__GMF{order}"] = rng.normal(mu(t) / order, SIGMA / order)
    df["accel_1b1_m_s2__ENV_BPFO"] = rng.lognormal(0.0, 0.3, n)
    df["record_id"] = [f"r{i}" for i in range(n)]
    df["case_id"] = np.arange(n) // 10
    df["seed"] = np.arange(n)
    df["speed_rpm"] = 1000.0
    df["friction"] = 0.03
    df["gmf_hz"] = 400.0
    df["1b1_bpfo_hz"] = 60.0
    df["cage_slip_mean"] = 0.01
    df["repeat"] = np.arange(n) % 3
    df["case_uid"] = "123"
    df["fault_severity"] = np.where(df["fault_type"] == "healthy", 0.0, 0.5)
    df["severity_class"] = np.where(df["fault_type"] == "healthy", None, "moderate")
    return df


def test_default_features_skip_labels_operating_points_and_ids():
    assert default_features(study_table()) == [
        FEATURE,
        "accel_1b1_m_s2__GMF1",
        "accel_1b1_m_s2__GMF3",
        "accel_1b1_m_s2__ENV_BPFO",
    ]


@pytest.mark.slow
def test_threshold_study_writes_tables_and_figures(tmp_path):
    import matplotlib.image

    df = study_table()
    out = tmp_path / "study"
    report = threshold_study(df, method="percentile", percentile=95, out_dir=out)
    assert isinstance(report, ThresholdReport)
    names = sorted(p.name for p in report.paths)
    assert names == sorted(
        [
            "levels.parquet",
            "rates.parquet",
            "gain.parquet",
            "false_alarms.parquet",
            "detection_heatmap.png",
            "harmonics_accel_1b1_m_s2.png",
            *(f"levels_{f}.png" for f in default_features(df)),
        ]
    )
    assert sorted(p.name for p in out.iterdir()) == names  # no temporary file left behind
    levels = pd.read_parquet(out / "levels.parquet")
    assert list(levels.columns) == list(LEVEL_COLUMNS) and len(levels) == 4 * 7
    pd.testing.assert_frame_equal(levels, report.levels, check_dtype=False)
    rates = pd.read_parquet(out / "rates.parquet")
    assert set(RATE_COLUMNS) | {"fault_type", "fault_location", "severity_class"} == set(rates.columns)
    assert set(rates["fault_class"]) == {"tooth_crack / gear1 / moderate"}
    gain = pd.read_parquet(out / "gain.parquet")
    assert len(gain) == 4 and gain["gain"].notna().all()
    for p in report.paths:
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            image = matplotlib.image.imread(p)
            assert image.ndim == 3 and image.shape[0] > 100
    with pytest.raises(dataclasses.FrozenInstanceError):
        report.levels = None


def test_threshold_study_without_out_dir_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    report = threshold_study(study_table(), [FEATURE])
    assert report.paths == () and not any(tmp_path.iterdir())
    assert list(report.levels["feature"].unique()) == [FEATURE]


@pytest.mark.slow
def test_figures_with_range_bins_and_missing_levels(tmp_path):
    df = table(n_healthy=30, n_faulty=10, torques=np.array([0.0, 3.0, 6.0]))
    df = df.drop(index=df.index[(df["torque_nm"] == 6.0) & (df["fault_type"] == "healthy")][2:])
    for bins in (None, [0, 4, 8]):
        lv = alarm_levels(df, [FEATURE], bins=bins, method="extreme")
        path = plot_feature_levels(df, lv, FEATURE, tmp_path / f"levels_{bins is None}.png")
        assert path.read_bytes()[:4] == b"\x89PNG"
        heat = plot_detection_heatmap(detection_rates(df, lv), tmp_path / f"heat_{bins is None}.png")
        assert heat.exists()
    bars = plot_harmonics_vs_load(df, [FEATURE], tmp_path / "bars.png", bins=[0, 4, 8])
    assert bars.exists()
