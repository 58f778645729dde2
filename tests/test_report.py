"""The HTML dataset report: its content against the dataset's own files, and the page in a headless browser.

The browser test opens the page in Chromium (Debian's ``chromium`` and ``chromium-driver``) through
selenium; it is skipped only when the browser is missing and ``CMSIM_REQUIRE_BROWSER`` is unset (CI sets it).
"""

import hashlib
import json
import math
import os
import shutil
from html.parser import HTMLParser

import pandas as pd
import pytest
from cli_helpers import cmsim

from cmsim.engine.reader import load_dataset
from cmsim.engine.runner import generate
from cmsim.engine.scenario import scenario_from_mapping

pytestmark = pytest.mark.slow  # a generated dataset and the command line in a fresh process

DESCRIPTION = "Tiny <b>report</b> dataset & its <script>alert(1)</script> text"
SCENARIO = {
    "name": "report tiny & co",
    "description": DESCRIPTION,
    "seed": 11,
    "record": {"duration_s": 0.1, "settle_s": 0.02, "channels": ["housing_accel", "tacho"]},
    "sweep": {"torque_nm": [40.0, 100.0], "speed_rpm": [1000.0], "cage_slip": [0.01], "repeats": 2},
    "split": {"method": "holdout", "axis": "torque_nm", "values": [100.0]},
    "faults": [
        {"type": "healthy"},
        {"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0},
        {"type": "inner_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0},
    ],
}
CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "ds"
    generate(scenario_from_mapping(SCENARIO), out, workers=1, progress=False)
    return out


@pytest.fixture(scope="module")
def page(dataset, tmp_path_factory):
    """(path, text) of the report written by the command line, in a folder of its own."""
    folder = tmp_path_factory.mktemp("page")
    out = cmsim("report", str(dataset), "-o", str(folder / "report.html"))
    assert out.returncode == 0, out.stderr
    assert os.listdir(folder) == ["report.html"]  # written atomically: no temporary file left beside it
    path = folder / "report.html"
    return path, path.read_text(encoding="utf-8")


class _Tables(HTMLParser):
    """The cell texts of every <table id=...> of a page: {id: [[cell, ...], ...]} (header row first)."""

    def __init__(self):
        super().__init__()
        self.tables, self.current, self.row, self.cell = {}, None, None, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table":
            self.current = self.tables.setdefault(attrs.get("id"), [])
        elif tag == "tr" and self.current is not None:
            self.row = []
            self.current.append(self.row)
        elif tag in ("td", "th") and self.row is not None:
            self.cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self.cell is not None:
            self.row.append("".join(self.cell))
            self.cell = None
        elif tag == "table":
            self.current = self.row = None

    def handle_data(self, data):
        if self.cell is not None:
            self.cell.append(data)


def _tables(text):
    parser = _Tables()
    parser.feed(text)
    return parser.tables


def test_counts_match_cases_parquet(dataset, page):
    cases = pd.read_parquet(dataset / "cases.parquet")
    tables = _tables(page[1])
    header, *rows = tables["counts-class-split"]
    assert header == ["class", "test", "train", "records"]
    by_class = {r[0]: [int(v) for v in r[1:]] for r in rows}
    assert set(by_class) == {"healthy", "outer_race_defect", "inner_race_defect", "all classes"}
    assert rows[0][0] == "healthy"
    for cls, (test, train, total) in by_class.items():
        sub = cases if cls == "all classes" else cases[cases["fault_type"] == cls]
        assert (test, train, total) == ((sub["split"] == "test").sum(), (sub["split"] == "train").sum(), len(sub))
    assert by_class["all classes"][2] == 12  # 2 torques x 3 classes x 2 repeats

    header, *rows = tables["counts-operating-point"]
    assert header[:2] == ["torque [N m]", "speed [rpm]"] and header[-1] == "records"
    for row in rows:
        at = cases[(cases["torque_nm"] == float(row[0])) & (cases["speed_rpm"] == float(row[1]))]
        for cls, n in zip(header[2:-1], row[2:-1], strict=True):
            assert int(n) == (at["fault_type"] == cls).sum()
        assert int(row[-1]) == len(at)
    assert sum(int(r[-1]) for r in rows) == len(cases)


def test_every_manifest_file_listed_with_its_hash_and_size(dataset, page):
    manifest = json.loads((dataset / "manifest.json").read_text())
    header, *rows = _tables(page[1])["files"]
    assert header == ["file", "rows", "size [bytes]", "SHA-256"]
    listed = {r[0]: r[1:] for r in rows}
    expected = {**manifest["files"], **{s["path"]: s for s in manifest["shards"]}}
    assert set(listed) == set(expected) and len(rows) == len(expected) == 2 + 6
    for name, (n_rows, size, sha) in listed.items():
        data = (dataset / name).read_bytes()
        assert sha == expected[name]["sha256"] == hashlib.sha256(data).hexdigest()
        assert int(size) == len(data) and int(n_rows) == expected[name]["rows"]
    manifest_sha = hashlib.sha256((dataset / "manifest.json").read_bytes()).hexdigest()
    assert f'id="manifest-sha256">{manifest_sha}<' in page[1]


def test_dataset_text_is_escaped_and_the_page_is_self_contained(page):
    text = page[1]
    assert "Tiny &lt;b&gt;report&lt;/b&gt; dataset &amp; its &lt;script&gt;alert(1)&lt;/script&gt; text" in text
    assert "<b>report" not in text and "<script" not in text.lower()
    assert "report tiny &amp; co" in text
    assert "http://" not in text and "https://" not in text and "<link" not in text
    sources = [a.split('"', 1)[0] for a in text.split(' src="')[1:]]
    assert len(sources) == 7 and all(s.startswith("data:image/png;base64,") for s in sources)
    summary = dict(_tables(text)["summary"])
    assert summary["root seed"] == "11" and summary["records"] == "12"
    # the resolved scenario, as stored, in a <details>
    stored = text.split('<pre id="scenario-json">', 1)[1].split("</pre>", 1)[0]
    import html

    assert json.loads(html.unescape(stored))["description"] == DESCRIPTION


def test_waveform_figure_axes_window_and_classes(dataset):
    from cmsim.report.figures import waveform_figure

    ds = load_dataset(dataset)
    fig = waveform_figure(ds, "accel_1b1_m_s2")
    axes = fig.get_axes()
    assert [ax.get_title(loc="left").split(":")[0] for ax in axes] == [
        "healthy",
        "inner_race_defect",
        "outer_race_defect",
    ]
    assert axes[-1].get_xlabel() == "time [ms]" and all(ax.get_ylabel() == "[m/s^2]" for ax in axes)
    assert all("(40 N m, 1000 rpm)" in ax.get_title(loc="left") for ax in axes)  # one shared operating point
    # the window spans three outer-race defect periods: BPFO = z/2 f_r (1 - d/D), 9 balls of 12.7 mm on the
    # pitch circle between the races (52.291 and 77.706 mm), f_r = 1000/60 Hz (Randall and Antoni 2011, MSSP 25, 485)
    pitch_m = (0.052291 + 0.077706) / 2
    bpfo_hz = 9 / 2 * 1000 / 60 * (1 - 0.0127 / pitch_m)
    t_ms = axes[0].get_lines()[0].get_xdata()
    assert t_ms[-1] + 1e3 / 75000 == pytest.approx(3e3 / bpfo_hz, abs=1e3 / 75000)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_a_dataset_without_records_still_gets_its_page(dataset):
    import dataclasses

    from cmsim.report import build_report

    ds = load_dataset(dataset)
    empty = dataclasses.replace(
        ds, checked_cases=ds.checked_cases.iloc[:0], checked_features=ds.checked_features.iloc[:0]
    )
    text = build_report(empty)
    assert "Not drawn: dataset: holds no records to draw" in text and "<img" not in text
    header, *rows = _tables(text)["counts-class-split"]
    assert rows == [["all classes", "0"]]


@pytest.mark.parametrize(
    "args, words, code",
    [
        (["-o", "{tmp}/r.png"], ["-o", ".html"], 2),
        (["-o", "{tmp}/missing/r.html"], ["-o", "does not exist"], 2),
        (["-o", "{ds}/r.html"], ["-o", "inside the dataset directory"], 2),
        (["-o", "{tmp}/r.html", "--channel", "accel_1b1"], ["--channel", "accel_1b1_m_s2"], 2),
    ],
)
def test_bad_report_paths_one_line_exit_2(dataset, tmp_path, args, words, code):
    args = [a.format(tmp=tmp_path, ds=dataset) for a in args]
    out = cmsim("report", str(dataset), *args)
    assert out.returncode == code, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and all(w in out.stderr for w in words)
    assert not list(tmp_path.iterdir()) and not (dataset / "r.html").exists()


def test_a_folder_that_is_no_dataset_exit_2(tmp_path):
    (tmp_path / "plain").mkdir()
    out = cmsim("report", str(tmp_path / "plain"), "-o", str(tmp_path / "r.html"))
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1 and "dataset" in out.stderr
    assert not (tmp_path / "r.html").exists()


def _browser():
    """A headless Chromium driven by selenium, with the browser console's log kept; None when missing."""
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        return None
    binary = CHROMIUM if os.path.exists(CHROMIUM) else shutil.which("chromium")
    driver = CHROMEDRIVER if os.path.exists(CHROMEDRIVER) else shutil.which("chromedriver")
    if not (binary and driver):
        return None
    options = webdriver.ChromeOptions()
    options.binary_location = binary
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1280,900"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(driver), options=options)


def test_page_in_a_headless_browser(page):
    browser = _browser()
    if browser is None:
        if os.environ.get("CMSIM_REQUIRE_BROWSER"):
            pytest.fail("CMSIM_REQUIRE_BROWSER is set but selenium, chromium or chromedriver is missing")
        pytest.skip("no chromium/chromedriver/selenium (install Debian's chromium and chromium-driver)")
    try:
        browser.get(page[0].resolve().as_uri())
        images = browser.execute_script(
            "return Array.from(document.images).map(i => {const r = i.getBoundingClientRect();"
            " return {alt: i.alt, complete: i.complete, natural: i.naturalWidth, width: r.width, height: r.height};})"
        )
        shard_rows = browser.execute_script("return document.querySelectorAll('#files tbody tr').length")
        title = browser.title
        log = browser.get_log("browser")
    finally:
        browser.quit()
    assert not [e for e in log if e.get("level") in ("SEVERE", "WARNING")], log
    assert title == "cmsim dataset report: report tiny & co"
    assert len(images) == 7  # waveforms, spectra, envelope spectra and four features against load
    for img in images:
        assert img["complete"] and img["natural"] > 0, img
        assert img["width"] > 0 and img["height"] > 0 and math.isfinite(img["width"]), img
    assert shard_rows == 8
