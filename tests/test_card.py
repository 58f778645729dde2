"""The dataset card: README.md in the Hugging Face datasets card format, read by the ``datasets`` package itself.

A small dataset (holdout split: the 100 N m records are the test split) is generated once; its card must let
``datasets.load_dataset(DIR)`` load the features with the train and test splits of cases.parquet (the counts
checked against cases.parquet, every label against its record's), and the records config the shards. The card
and its split files are cmsim's files: verify passes, checks the split files, a resume and --force handle them.
"""

import json
import shutil

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from cmsim.cli import run
from cmsim.engine.runner import generate
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.engine.verify import verify_dataset
from cmsim.io import layout

SCENARIO = {
    "name": "card",
    "seed": 7,
    "record": {"duration_s": 0.01, "settle_s": 0.005, "channels": ["housing_accel", "tacho"]},
    "sweep": {"torque_nm": [40.0, 100.0], "speed_rpm": [1000.0], "repeats": 3},
    "split": {"method": "holdout", "axis": "torque_nm", "values": [100.0]},
    "faults": [{"type": "healthy"}, {"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0}],
}
RECORDS = 12  # 2 faults x 2 torques x 3 repeats; the 6 records at 100 N m are the test split


def scenario():
    return scenario_from_mapping(json.loads(json.dumps(SCENARIO)))


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("card") / "ds"
    generate(scenario(), out, workers=1, progress=False, records_per_shard=4)
    return out


@pytest.fixture
def ds(built, tmp_path):
    copy = tmp_path / "ds"
    shutil.copytree(built, copy, symlinks=True)
    return copy


def hf_load(path, tmp_path, *args, **kw):
    datasets = pytest.importorskip("datasets")
    return datasets.load_dataset(str(path), *args, cache_dir=str(tmp_path / "hf-cache"), **kw)


@pytest.fixture(autouse=True)
def offline(monkeypatch):
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")


def test_generate_writes_the_card_and_verify_accepts_it(built):
    text = (built / "README.md").read_text()
    assert text.startswith("---\nlicense: ")
    assert {p.name for p in built.glob("features-*.parquet")} == {"features-train.parquet", "features-test.parquet"}
    assert layout.foreign_entries(built) == []
    assert verify_dataset(built) == []
    # units of the channels and the features' definitions are in the card
    assert "| `accel_1b1_m_s2` | m/s^2 |" in text
    assert "| `torque_nm` | input torque [N m] |" in text
    assert "`accel_1b1_m_s2__RMS`" in text and "[m/s^2]" in text
    assert "cmsim_version: " in text and '"card"' in text


def test_datasets_loads_the_features_with_the_splits_of_cases_parquet(built, tmp_path):
    loaded = hf_load(built, tmp_path)
    cases = pd.read_parquet(built / "cases.parquet")
    counts = cases["split"].value_counts().to_dict()
    assert counts == {"train": RECORDS // 2, "test": RECORDS // 2}  # the scenario's holdout, by hand
    assert set(loaded) == {"train", "test"}
    for split in ("train", "test"):
        part = loaded[split].to_pandas()
        assert len(part) == counts[split]
        assert set(part["split"]) == {split}
        expected = cases.set_index("record_id").loc[part["record_id"]]
        for label in ("fault_type", "fault_severity", "torque_nm", "group_id"):
            assert list(part[label]) == list(expected[label]), label
        assert set(part.loc[:, "torque_nm"]) == ({100.0} if split == "test" else {40.0})


def test_datasets_loads_the_records_config(built, tmp_path):
    records = hf_load(built, tmp_path, "records", split="full")
    cases = pd.read_parquet(built / "cases.parquet")
    assert sorted(records["record_id"]) == sorted(cases["record_id"])
    row = records[0]
    assert len(row["accel_1b1_m_s2"]) == round(0.01 * 75000)  # duration_s x sample_rate_hz


def test_verify_reports_a_stale_split_file_and_cmsim_card_rewrites_it(ds, capsys):
    path = ds / "features-train.parquet"
    frame = pq.read_table(path).to_pandas()
    pq.write_table(pa.Table.from_pandas(frame.iloc[1:], preserve_index=False), path)
    problems = verify_dataset(ds)
    assert problems == ["features-train.parquet: differs from the rows of split 'train' in features.parquet"]
    (ds / "features-test.parquet").unlink()
    assert "features-test.parquet: missing; the card names it ('cmsim card' writes it)" in verify_dataset(ds)
    assert run(["card", str(ds), "--license", "cc-by-4.0"]) == 0
    assert verify_dataset(ds) == []
    assert 'license: "cc-by-4.0"' in (ds / "README.md").read_text()
    assert run(["card", str(ds)]) == 0  # the licence of the card is kept
    assert 'license: "cc-by-4.0"' in (ds / "README.md").read_text()
    capsys.readouterr()


def test_cmsim_card_refuses_a_damaged_dataset_in_one_line(ds, capsys):
    (ds / "cases.parquet").write_bytes(b"not parquet")
    before = (ds / "README.md").read_bytes()
    assert run(["card", str(ds)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cases.parquet" in err
    assert (ds / "README.md").read_bytes() == before
    assert run(["card", str(ds), "--license", " "]) == 2


def test_a_dataset_without_a_card_verifies_and_gets_one(ds, tmp_path):
    for name in ("README.md", "features-train.parquet", "features-test.parquet"):
        (ds / name).unlink()
    assert verify_dataset(ds) == []  # a dataset written before cards
    assert run(["card", str(ds)]) == 0
    assert verify_dataset(ds) == [] and len(hf_load(ds, tmp_path)["test"]) == RECORDS // 2


def test_resume_and_force_handle_the_card(ds):
    card = (ds / "README.md").read_bytes()
    (ds / "README.md").write_text("edited")
    result = generate(scenario(), ds, workers=1, progress=False, records_per_shard=4)  # a resume: nothing to run
    assert result.skipped_shards == result.shards
    assert (ds / "README.md").read_bytes() == card and verify_dataset(ds) == []
    other = json.loads(json.dumps(SCENARIO))
    other["sweep"]["torque_nm"] = [40.0]
    other["split"] = {"method": "none"}
    generate(scenario_from_mapping(other), ds, workers=1, progress=False, records_per_shard=4, force=True)
    assert not (ds / "features-test.parquet").exists()  # the old card's file of a split that is no more
    assert verify_dataset(ds) == []
    assert "features-train.parquet" in (ds / "README.md").read_text()
