"""Dataset figures (``cmsim plot``, :func:`cmsim.plots.dataset.dataset_figure`) read from their Figure objects.

Two datasets: a synthetic one held in memory, whose records are sines and amplitude-modulated carriers of
known amplitude (so the drawn amplitudes are checked against closed forms: a Hann-windowed sine on a bin
reads its amplitude, the envelope of A (1 + m cos(2 pi f t)) cos(2 pi fc t) holds A m at f), and a small
generated one (healthy, an outer-race spall, a root crack; 2 torques x 2 frictions, 0.1 s records) on
which every kind is rendered, through the API and the command line.
"""

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_helpers import cmsim

from cmsim.engine.reader import Dataset
from cmsim.errors import InputError
from cmsim.plots.dataset import KINDS, dataset_figure
from cmsim.plots.dataset_spectra import DYNAMIC_RANGE_DB

UNIT = re.compile(r"\[[^\]]+\]")
FS = 10240.0
N = 10240  # 1 s records: 1 Hz bins, every tone below on a bin
GMF_HZ = 200.0
SHAFT_HZ = 10.0
BPFO_HZ = 37.0
CARRIER_HZ = 3000.0


class Synthetic(Dataset):
    """A dataset held in memory: cases, features and records given as arrays."""

    def iter_records(self, channels=None):
        arrays = self.manifest["_arrays"]
        ids = list(self.checked_cases["record_id"])
        yield ids, {c: arrays[c] for c in (channels or self.channels)}


def _synthetic():
    """12 records: healthy and an outer-race fault at 1b1, at torques 60, 10, 20 N m (that order), two
    repeats; the force a GMF sine of amplitude torque / 10 (+ 3 N for the fault), the acceleration a carrier
    modulated at BPFO (index 0.5 for the fault, 0 healthy), the orbit of 1b1 a circle at 4 revolutions of
    the slowest shaft per second."""
    t = np.arange(N) / FS
    rows, force, accel, ox, oy = [], [], [], [], []
    k = 0
    for torque in (60.0, 10.0, 20.0):
        for cls in ("outer_race_defect", "healthy"):
            for repeat in (0, 1):
                faulty = cls != "healthy"
                rows.append(
                    {
                        "record_id": f"r{k:02d}",
                        "fault_type": cls,
                        "fault_location": "1b1:outer" if faulty else "none",
                        "fault_severity": 1e-3 if faulty else 0.0,
                        "torque_nm": torque,
                        "speed_rpm": 600.0,
                        "friction": 0.03,
                        "cage_slip": 0.0,
                        "repeat": repeat,
                        "gmf_hz": GMF_HZ,
                        "shaft1_hz": SHAFT_HZ,
                        "shaft2_hz": 4.0,
                        "1b1_bpfo_hz": BPFO_HZ,
                        "1b1_bpfi_hz": 53.0,
                        "1b1_bsf_hz": 24.0,
                        "1b1_ftf_hz": 4.1,
                    }
                )
                force.append((torque / 10 + (3.0 if faulty else 0.0)) * np.sin(2 * np.pi * GMF_HZ * t + 0.3 * k))
                m = 0.5 if faulty else 0.0
                accel.append(2.0 * (1 + m * np.cos(2 * np.pi * BPFO_HZ * t)) * np.cos(2 * np.pi * CARRIER_HZ * t))
                r = 1e-6 * torque / 10
                ox.append(r * np.cos(2 * np.pi * 4.0 * t))
                oy.append(r * np.sin(2 * np.pi * 4.0 * t))
                k += 1
    cases = pd.DataFrame(rows)
    feats = cases[["record_id", "fault_type", "torque_nm"]].copy()
    feats["accel_1b1_m_s2__Kurtosis"] = 3.0 + 0.01 * np.arange(len(cases))
    feats["accel_1b1_m_s2__RMS"] = [np.std(a) for a in accel]
    arrays = {
        "bearing_1b1_force_loa_n": np.array(force, np.float32),
        "accel_1b1_m_s2": np.array(accel, np.float32),
        "1b1_x_m": np.array(ox, np.float32),
        "1b1_y_m": np.array(oy, np.float32),
    }
    units = {"bearing_1b1_force_loa_n": "N", "accel_1b1_m_s2": "m/s^2", "1b1_x_m": "m", "1b1_y_m": "m"}
    manifest = {
        "channels": [{"name": c, "unit": u} for c, u in units.items()],
        "sample_rate_hz": FS,
        "samples_per_record": N,
        "scenario": {"features": {"envelope_band_hz": [2000.0, 4000.0]}},
        "feature_definitions": {"accel_1b1_m_s2__RMS": "RMS of the mean-removed signal [m/s^2]"},
        "_arrays": arrays,
    }
    return Synthetic(Path("."), manifest, cases, feats)


@pytest.fixture(scope="module")
def synthetic():
    return _synthetic()


def _close(fig):
    import matplotlib.pyplot as plt

    plt.close(fig)


def _legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def _title(ax):
    """The axes' title, its wrapped lines joined by spaces."""
    return " ".join((ax.get_title(loc="left") or ax.get_title()).split())


# -- closed forms on the synthetic dataset ----------------------------------------------------------------


def test_spectrum_reads_each_group_mean_amplitude_in_the_channel_unit(synthetic):
    """Per torque (healthy and fault averaged: 4 records), the line at 1 x GMF reads the mean sine amplitude
    (torque / 10 + 1.5 N); in Hz the peak sits at GMF; labels carry units; the title names the averaging."""
    fig = dataset_figure(synthetic, "spectrum", group="torque_nm")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "amplitude [N]" and "GMF" in ax.get_xlabel() and UNIT.search(ax.get_xlabel())
    assert _legend_texts(ax) == ["10 N m (4)", "20 N m (4)", "60 N m (4)"]  # numeric order, not record order
    title = _title(ax)
    assert "one line per torque" in title and "12 records" in title
    assert "averaged over fault class healthy, outer_race_defect at 1b1:outer" in title
    for line, torque in zip(ax.get_lines(), (10.0, 20.0, 60.0), strict=False):
        orders, amp = line.get_data()
        near = np.abs(orders - 1.0) < 0.05
        assert amp[near].max() == pytest.approx(torque / 10 + 1.5, rel=1e-3)
    _close(fig)
    fig = dataset_figure(synthetic, "spectrum", x="hz", group="torque_nm")
    ax = fig.axes[0]
    f, a = ax.get_lines()[0].get_data()
    assert ax.get_xlabel() == "frequency [Hz]" and f[np.argmax(a)] == pytest.approx(GMF_HZ, abs=0.5)
    _close(fig)


def test_many_groups_are_stacked_on_shared_axes_in_order(synthetic):
    """12 groups (one per record): one panel each, top to bottom in order, the same amplitude axis."""
    fig = dataset_figure(synthetic, "spectrum", group="record_id")
    assert len(fig.axes) == 12 and "one panel per record_id" in _title(fig.axes[0])
    assert [_legend_texts(ax)[0] for ax in fig.axes] == [f"r{k:02d} (1)" for k in range(12)]
    assert {ax.get_ylim() for ax in fig.axes} == {fig.axes[0].get_ylim()} and fig.axes[-1].get_xlabel()
    assert fig.get_supylabel() == "amplitude [N]"
    orders, amp = fig.axes[2].get_lines()[0].get_data()  # r02: 60 N m healthy, 6 N at 1 x GMF
    assert amp[np.abs(orders - 1) < 0.05].max() == pytest.approx(6.0, rel=1e-3)
    _close(fig)


def test_where_keeps_only_the_records_it_selects(synthetic):
    """With --where on the fault class and torque, the one line is the mean of those two records only."""
    fig = dataset_figure(synthetic, "spectrum", where="fault_type == 'healthy' and torque_nm >= 20")
    ax = fig.axes[0]
    assert _legend_texts(ax) == ["20 N m (2)", "60 N m (2)"]  # one class left: grouped by operating point
    title = _title(ax)
    assert "4 records where fault_type == 'healthy' and torque_nm >= 20" in title and "averaged" not in title
    orders, amp = ax.get_lines()[1].get_data()
    assert amp[np.abs(orders - 1) < 0.05].max() == pytest.approx(6.0, rel=1e-3)  # 60 N m healthy: 6 N
    _close(fig)
    with pytest.raises(InputError, match="keeps no record"):
        dataset_figure(synthetic, "spectrum", where="torque_nm > 1000")
    with pytest.raises(InputError, match="--where.*not a query"):
        dataset_figure(synthetic, "spectrum", where="torque_nm >>> 3")
    with pytest.raises(InputError, match="--group.*allowed: class, operating_point"):
        dataset_figure(synthetic, "spectrum", group="colour")


def test_waterfall_spans_its_dynamic_range_below_the_peak(synthetic):
    fig = dataset_figure(synthetic, "waterfall")
    ax = fig.axes[0]
    image = ax.collections[0].get_array()
    assert image.max() == pytest.approx(0.0) and image.min() == pytest.approx(-DYNAMIC_RANGE_DB)
    # most of the map is not floor: the peak rows show the GMF line at 0 dB, and the colour bar names its reference
    colorbar = fig.axes[1]
    assert colorbar.get_ylabel() == "amplitude [dB re 7.5 N]"  # 60 N m: 6 N healthy, 9 N fault, mean 7.5
    assert [t.get_text() for t in ax.get_yticklabels()] == ["10 N m (4)", "20 N m (4)", "60 N m (4)"]
    _close(fig)


def test_envelope_marks_the_bearing_lines_and_reads_the_modulation(synthetic):
    """The envelope of 2 (1 + 0.5 cos(2 pi BPFO t)) cos(2 pi fc t) holds 2 x 0.5 = 1 m/s^2 at BPFO; the
    healthy carrier none; BPFO is marked at its frequency, in Hz and in shaft orders."""
    fig = dataset_figure(synthetic, "envelope", x="hz")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "envelope amplitude [m/s^2]" and ax.get_xlabel() == "frequency [Hz]"
    labels = _legend_texts(ax)
    assert labels[:2] == ["healthy (6)", "outer_race_defect at 1b1:outer (6)"]
    assert any(s.startswith("BPFO 1b1 37 Hz") for s in labels) and any(s.startswith("FTF 1b1") for s in labels)
    healthy, faulty = ax.get_lines()[:2]
    f, a = faulty.get_data()
    near = np.abs(f - BPFO_HZ) < 1.0
    assert a[near].max() == pytest.approx(1.0, rel=0.02)
    assert healthy.get_data()[1][near].max() < 0.01
    marks = [ln.get_xdata()[0] for ln in ax.get_lines()[2:]]
    assert pytest.approx(BPFO_HZ) in marks and pytest.approx(2 * BPFO_HZ) in marks
    assert "per fault class" in _title(ax) and "band 2000-4000 Hz" in _title(ax)
    _close(fig)
    fig = dataset_figure(synthetic, "envelope")
    ax = fig.axes[0]
    assert "shaft1" in ax.get_xlabel() and UNIT.search(ax.get_xlabel())
    assert pytest.approx(BPFO_HZ / SHAFT_HZ) in [ln.get_xdata()[0] for ln in ax.get_lines()[2:]]
    _close(fig)


def test_orbit_draws_the_last_revolutions_of_the_slowest_shaft_sorted_by_torque(synthetic):
    fig = dataset_figure(synthetic, "orbit", channel="1b1")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "1b1 x [um]" and ax.get_ylabel() == "1b1 y [um]"
    assert _legend_texts(ax) == ["10 N m", "20 N m", "60 N m"]
    title = _title(ax)
    assert "last 3 revolutions of the slowest shaft" in title and "fault class healthy (of 2)" in title
    span = int(round(3 * FS / 4.0))  # shaft2 at 4 Hz is the slowest
    x_um = synthetic.manifest["_arrays"]["1b1_x_m"][2] * 1e6  # r02: the first healthy record at 60 N m
    line = ax.get_lines()[-1]
    assert len(line.get_xdata()) == span and line.get_xdata()[-1] == pytest.approx(x_um[-1])
    _close(fig)
    with pytest.raises(InputError, match="--channel.*allowed: 1b1"):
        dataset_figure(synthetic, "orbit", channel="2b2")


def test_features_against_load_per_class(synthetic):
    fig = dataset_figure(synthetic, "features", feature="RMS")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "torque [N m]" and ax.get_ylabel() == "accel_1b1_m_s2__RMS [m/s^2]"
    assert _legend_texts(ax) == ["healthy (6)", "outer_race_defect at 1b1:outer (6)"]
    # the healthy line: the mean RMS of a carrier of amplitude 2 is 2 / sqrt(2) at every torque
    assert ax.get_lines()[0].get_ydata() == pytest.approx([np.sqrt(2)] * 3, rel=1e-3)
    assert "one colour per fault class" in _title(ax) and "averaged" not in _title(ax)
    _close(fig)
    fig = dataset_figure(synthetic, "features", feature="accel_1b1_m_s2__Kurtosis")
    assert fig.axes[0].get_ylabel() == "accel_1b1_m_s2__Kurtosis [1]"
    _close(fig)
    with pytest.raises(InputError, match="--feature.*did you mean 'RMS'"):
        dataset_figure(synthetic, "features", feature="RMSS")


def test_harmonics_bars_per_operating_point(synthetic):
    fig = dataset_figure(synthetic, "harmonics")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "amplitude [N]"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["10 N m (4)", "20 N m (4)", "60 N m (4)"]
    first = [p.get_height() for p in ax.containers[0]]  # 1 x GMF, flat-top amplitudes
    assert first == pytest.approx([2.5, 3.5, 7.5], rel=1e-3)
    _close(fig)


def test_a_channel_the_dataset_lacks_is_refused_listing_those_it_has(synthetic):
    with pytest.raises(InputError) as err:
        dataset_figure(synthetic, "spectrum", channel="accel_2b2_m_s2")
    assert err.value.field == "--channel" and "accel_1b1_m_s2" in str(err.value)
    with pytest.raises(InputError, match="allowed: spectrum, harmonics"):
        dataset_figure(synthetic, "spectra")
    # a dataset without the default channels: the default is refused, naming those it has
    manifest = dict(synthetic.manifest)
    manifest["channels"] = [c for c in manifest["channels"] if c["name"].endswith(("_x_m", "_y_m"))]
    orbits_only = Synthetic(Path("."), manifest, synthetic.checked_cases, synthetic.checked_features)
    with pytest.raises(InputError) as err:
        dataset_figure(orbits_only, "spectrum")
    assert err.value.field == "--channel" and "give --channel, one of: 1b1_x_m, 1b1_y_m" in str(err.value)


# -- a generated dataset: every kind, and the command line --------------------------------------------------

TINY = {
    "name": "tiny_plots",
    "seed": 5,
    "record": {
        "duration_s": 0.1,
        "settle_s": 0.02,
        "channels": ["bearing_forces", "housing_accel", "dte", "tacho", "orbits"],
    },
    "sweep": {"torque_nm": [20.0, 60.0], "speed_rpm": [1000.0], "friction": [0.0, 0.03], "cage_slip": [0.01]},
    "split": {"method": "none"},
    "faults": [
        {"type": "healthy"},
        {"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 5.0},
        {"type": "root_crack", "gear": 1, "tooth": 0, "depth_mm": 1.5},
    ],
}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    from cmsim import generate
    from cmsim.engine.scenario import scenario_from_mapping

    out = tmp_path_factory.mktemp("plots") / "ds"
    generate(scenario_from_mapping(TINY), out, workers=2, progress=False)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("kind", [k for k in KINDS if k != "resonance"])
def test_every_kind_renders_with_units_and_its_grouping(tiny, kind):
    fig = dataset_figure(tiny, kind)
    ax = fig.axes[0]
    assert UNIT.search(ax.get_xlabel()) or kind == "harmonics"
    assert UNIT.search(ax.get_ylabel()) or kind == "waterfall"
    title = _title(ax)
    assert "12 records" in title or kind == "orbit"
    grouping = {"harmonics": "operating point", "waterfall": "operating point", "orbit": "one record per torque"}
    assert grouping.get(kind, "fault class") in title
    fig.canvas.draw()
    box = fig.bbox
    for text in (ax.title, ax._left_title, ax.xaxis.label, ax.yaxis.label):  # nothing clipped
        extent = text.get_window_extent()
        if text.get_text():
            assert box.x0 - 1 <= extent.x0 and extent.x1 <= box.x1 + 1 and extent.y1 <= box.y1 + 1, text.get_text()
    _close(fig)


@pytest.mark.slow
def test_orbit_of_the_generated_dataset_keeps_one_friction_and_its_clearance(tiny):
    from cmsim.transmission import paper_transmission

    fig = dataset_figure(tiny, "orbit", where="friction == 0.03")
    ax = fig.axes[0]
    labels = _legend_texts(ax)
    play_um = paper_transmission().bearings["1b1"].radial_play_m * 1e6
    assert labels == [f"clearance {play_um:.3g} um", "20 N m", "60 N m"]
    circle = ax.get_lines()[0]
    assert np.hypot(circle.get_xdata(), circle.get_ydata()) == pytest.approx(play_um)
    assert "friction coefficient 0.03" in _title(ax) and "fault class healthy (of 3)" in _title(ax)
    # 0.1 s at 1000 rpm holds 1.67 revolutions: all of the record is drawn and the title says so
    assert len(ax.get_lines()[1].get_xdata()) == 7500 and "last 1.67 revolutions" in _title(ax)
    _close(fig)


@pytest.mark.slow
def test_cli_plot_writes_each_new_kind_and_refuses_bad_input_in_one_line(tiny, tmp_path):
    for args in (
        ["--kind", "envelope", "--x", "hz"],
        ["--kind", "features", "--feature", "Kurtosis"],
        ["--kind", "spectrum", "--where", "friction == 0.03", "--group", "class"],
    ):
        png = tmp_path / f"{args[1]}.png"
        out = cmsim("plot", str(tiny), *args, "-o", str(png))
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == f"plot written to {png}" and png.read_bytes()[:4] == b"\x89PNG"
    png = str(tmp_path / "x.png")
    for args, words in (
        (["--kind", "spectrum", "-o", str(tmp_path / "missing" / "x.png")], ["-o:", "does not exist"]),
        (["--kind", "spectrum", "--channel", "accel_9z9_m_s2", "-o", png], ["--channel:", "accel_1b1_m_s2"]),
        (["--kind", "orbit", "--channel", "3b3", "-o", png], ["--channel:", "1b1, 1R1"]),
        (["--kind", "spectrum", "--where", "nope == 1", "-o", png], ["--where:"]),
        (["--kind", "features", "--feature", "Nope", "-o", png], ["--feature:"]),
        (["--kind", "spectrum", "--x", "rpm", "-o", png], ["--x"]),
    ):
        out = cmsim("plot", str(tiny), *args)
        assert out.returncode == 2, (args, out.stderr)
        err = out.stderr.strip()
        assert len(err.splitlines()) == 1 and all(w in err for w in words), err
    assert not (tmp_path / "x.png").exists()


@pytest.mark.slow
def test_cli_simulate_plot_names_the_files_it_wrote(tiny, tmp_path):
    out = cmsim(
        "simulate", "--torque-nm", "60", "--speed-rpm", "1000", "--duration-s", "0.05", "--settle-s", "0.02",
        "--friction", "0.03", "--plot", str(tmp_path),
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    written = [line.removeprefix("plot written to ") for line in out.stdout.splitlines() if "plot written" in line]
    assert sorted(Path(p).name for p in written) == ["dte.png", "orbits.png", "pair_forces.png", "spectrum.png"]
    assert all(Path(p).read_bytes()[:4] == b"\x89PNG" for p in written)


# -- the geometry and threshold figures ---------------------------------------------------------------------


def _inside(fig, artist):
    box, extent = fig.bbox, artist.get_window_extent()
    return box.x0 - 1 <= extent.x0 and extent.x1 <= box.x1 + 1 and box.y0 - 1 <= extent.y0 and extent.y1 <= box.y1 + 1


def test_geometry_figure_keeps_titles_and_labels_inside_and_its_legend_off_the_panels(paper_pair):
    from cmsim.plots.geometry import geometry_figure

    fig = geometry_figure(paper_pair)
    fig.canvas.draw()
    for ax in fig.axes:
        for text in (ax.title, ax.xaxis.label, ax.yaxis.label):
            assert _inside(fig, text), text.get_text()
        assert UNIT.search(ax.get_xlabel()) and UNIT.search(ax.get_ylabel())
    [legend] = fig.legends
    assert _inside(fig, legend)
    for ax in fig.axes:
        assert not legend.get_window_extent().overlaps(ax.get_window_extent())
    _close(fig)


def _threshold_table(seed=0):
    """Healthy and cracked records at three torques, one Gaussian feature per channel metric."""
    rng = np.random.default_rng(seed)
    rows = []
    for kind, shift, n in (("healthy", 0.0, 40), ("tooth_crack", 2.0, 10)):
        t = np.repeat([10.0, 20.0, 30.0], n)
        rows.append(
            pd.DataFrame(
                {
                    "fault_type": kind,
                    "fault_location": "none" if kind == "healthy" else "gear1",
                    "severity_class": "none" if kind == "healthy" else "single",
                    "torque_nm": t,
                    "accel_1b1_m_s2__GMF2": rng.normal(1 + 0.1 * t + shift, 0.2),
                }
            )
        )
    return pd.concat(rows, ignore_index=True)


def test_threshold_figures_label_units_and_the_heat_map_scale():
    from cmsim.thresholds import alarm_levels, detection_rates
    from cmsim.thresholds.plots import detection_heatmap_figure, feature_levels_figure, harmonics_vs_load_figure

    df = _threshold_table()
    feature = "accel_1b1_m_s2__GMF2"
    levels = alarm_levels(df, [feature], method="sigma", k=3.0)
    fig = feature_levels_figure(df, levels, feature)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "torque [N m]" and ax.get_ylabel() == "accel_1b1_m_s2__GMF2 [m/s^2]"
    assert any(t.startswith("single level") for t in _legend_texts(ax))
    fig.canvas.draw()
    assert not ax.get_legend().get_window_extent().overlaps(ax.get_window_extent())  # beside the points
    _close(fig)
    rates = detection_rates(df, levels)
    fig = detection_heatmap_figure(rates, by="torque_nm")
    ax, colorbar = fig.axes[0], fig.axes[-1]
    assert colorbar.get_ylabel() == "detection rate [%]" and ax.images[0].get_clim() == (0.0, 100.0)
    # the crack is 10 sigma above the healthy level at every torque: all of it is detected, drawn as 100
    assert np.nanmax(ax.images[0].get_array()) == pytest.approx(100.0)
    ticks = [t.get_text() for t in ax.get_xticklabels()]
    assert ticks[-2:] == ["all (per-bin levels)", "all (single level)"] and ax.get_xlabel() == "bin of torque [N m]"
    assert [t.get_text() for t in ax.get_yticklabels()] == ["tooth_crack / gear1 / single fault"]
    _close(fig)
    fig = harmonics_vs_load_figure(df, [feature])
    ax = fig.axes[0]
    assert ax.get_xlabel() == "torque [N m]" and ax.get_ylabel().endswith("[m/s^2]")
    _close(fig)
