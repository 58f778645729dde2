"""cmsim.ml: windows of the records, leakage-safe splits, bounded memory, the torch adapter.

Two datasets of one scenario are generated, 4 records per shard: ``one`` (4 records, one shard) and ``ten``
(40 records, ten shards). For the window checks, a copy of ``ten`` has its samples replaced by marks
(record index x 10000 + sample index, exact in float32) and its manifest rehashed: a window that crossed
from one record into the next, or skipped a sample, would show in its marks.
"""

import hashlib
import json
import shutil
import subprocess
import sys
import tracemalloc

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from cmsim.engine.reader import load_dataset
from cmsim.engine.runner import generate
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.errors import InputError
from cmsim.ml import group_split, window_count, windows

SAMPLES = 750  # duration_s x sample_rate_hz = 0.01 s x 75 kHz
CHANNELS = ["accel_1b1_m_s2", "accel_2b2_m_s2"]


def scenario(repeats: int):
    return scenario_from_mapping(
        {
            "name": "ml",
            "seed": 5,
            "record": {"duration_s": 0.01, "settle_s": 0.005, "channels": ["housing_accel", "tacho"]},
            "sweep": {"torque_nm": [40.0, 100.0], "speed_rpm": [1000.0], "repeats": repeats},
            "split": {"method": "holdout", "axis": "torque_nm", "values": [100.0]},
            "faults": [
                {"type": "healthy"},
                {"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0},
            ],
        }
    )


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("ml")
    for name, repeats in (("one", 1), ("ten", 10)):
        generate(scenario(repeats), root / name, workers=1, progress=False, records_per_shard=4)
    return root


@pytest.fixture(scope="module")
def marked(built):
    """``ten`` with every sample replaced by its mark: record index (in cases.parquet's order) x 10000 + sample."""
    root = built / "marked"
    shutil.copytree(built / "ten", root, symlinks=True)
    manifest = json.loads((root / "manifest.json").read_text())
    index = {rid: i for i, rid in enumerate(load_dataset(root).cases["record_id"])}
    for entry in manifest["shards"]:
        path = root / entry["path"]
        table = pq.read_table(path)
        ids = table.column("record_id").to_pylist()
        for c, name in enumerate(table.column_names):
            if name == "record_id":
                continue
            marks = [[index[r] * 10000.0 + s for s in range(SAMPLES)] for r in ids]
            table = table.set_column(c, name, pa.array(marks, type=pa.list_(pa.float32())))
        pq.write_table(table, path, compression="zstd")
        entry["sha256"] = hashlib.sha256(path.read_bytes()).hexdigest()
    (root / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True))
    return root, index


def every_window(*args, **kw):
    return [b for b in windows(*args, with_index=True, **kw)]


@pytest.mark.parametrize(("length", "hop", "per_record"), [(128, 100, 7), (750, 1, 1), (100, 650, 2), (64, 64, 11)])
def test_window_counts_and_shapes_are_exact(built, length, hop, per_record):
    # per_record by hand: floor((750 - length) / hop) + 1
    assert window_count(SAMPLES, length, hop) == per_record
    ds = load_dataset(built / "ten")
    train = int((ds.cases["split"] == "train").sum())
    assert train == 20  # the 40 N m half, by the scenario
    batches = every_window(ds, CHANNELS, length, hop, split="train", batch_size=16)
    total = per_record * train
    assert [len(b[0]) for b in batches] == [16] * (total // 16) + ([total % 16] if total % 16 else [])
    for x, y, rid, start in batches:
        assert x.shape == (len(x), 2, length) and x.dtype == np.float32
        assert y.shape == rid.shape == start.shape == (len(x),)
    rids = np.concatenate([b[2] for b in batches])
    assert sorted(set(rids)) == sorted(ds.cases.loc[ds.cases["split"] == "train", "record_id"])
    assert all(n == per_record for n in np.unique(rids, return_counts=True)[1])
    assert len(list(windows(ds, CHANNELS, length, hop, split="train", batch_size=16, drop_last=True))) == total // 16


def test_no_window_mixes_two_records(marked):
    root, index = marked
    ds = load_dataset(root)
    labels = ds.cases.set_index("record_id")["fault_type"]
    for x, y, rid, start in every_window(ds, CHANNELS, 200, 90, batch_size=7, shuffle=True, seed=3):
        record = x // 10000  # the record each sample comes from
        assert (record == record[:, :, :1]).all()
        assert (record[:, 0, 0] == [index[r] for r in rid]).all()
        sample = x - record * 10000  # contiguous samples from the window's start
        assert (sample == start[:, None, None] + np.arange(200)).all()
        assert (start % 90 == 0).all() and (start + 200 <= SAMPLES).all()
        assert list(y) == list(labels.loc[rid])


def test_windows_are_the_records_samples(built):
    ds = load_dataset(built / "one")
    ids, values = ds.channel(CHANNELS[1])
    row = {r: i for i, r in enumerate(ids)}
    for x, _, rid, start in every_window(ds, CHANNELS, 300, 150, batch_size=5):
        for k in range(len(x)):
            assert np.array_equal(x[k, 1], values[row[rid[k]], start[k] : start[k] + 300])


def test_shuffle_keeps_the_windows_and_follows_its_seed(built):
    ds = load_dataset(built / "ten")

    def keys(**kw):
        batches = every_window(ds, CHANNELS, 256, 128, batch_size=9, **kw)
        return [(r, int(s)) for b in batches for r, s in zip(b[2], b[3], strict=True)]

    plain, a, b, c = keys(), keys(shuffle=True, seed=1), keys(shuffle=True, seed=1), keys(shuffle=True, seed=2)
    assert sorted(plain) == sorted(a) == sorted(c) and len(set(plain)) == len(plain) == 40 * 4
    assert a == b and a != plain and a != c


def test_group_split_never_puts_a_group_in_two_splits(built):
    ds = load_dataset(built / "ten")
    cases = ds.cases
    assert cases["group_id"].nunique() == 4  # 2 faults x 2 torques, 10 repeats each
    for seed in range(20):
        split = group_split(cases, {"train": 0.5, "validation": 0.25, "test": 0.25}, seed=seed)
        assert list(split.index) == list(cases["record_id"])
        per_group = split.groupby(cases.set_index("record_id")["group_id"]).nunique()
        assert (per_group == 1).all()
        groups = cases.groupby(split.to_numpy())["group_id"].nunique().to_dict()
        assert groups == {"train": 2, "validation": 1, "test": 1}
    split = group_split(ds, seed=4)  # 80 / 20 of 4 groups: round(3.2) = 3 and 1
    test_ids = set(split.index[split == "test"])
    assert cases.loc[cases["record_id"].isin(test_ids), "group_id"].nunique() == 1
    seen = {r for b in every_window(ds, CHANNELS, 375, 375, split="test", assignment=split) for r in b[2]}
    assert seen == test_ids


def test_bad_input_is_refused_in_one_line(built):
    ds = load_dataset(built / "one")
    cases = [
        ({"length": 751}, "length"),
        ({"hop": 0}, "hop"),
        ({"split": "val"}, "split"),
        ({"channels": ["accel_9"]}, "channels"),
        ({"label": "fault"}, "label"),
        ({"batch_size": 1.5}, "batch_size"),
    ]
    for over, path in cases:
        kw = {"channels": CHANNELS, "length": 100, "hop": 50, **over}
        with pytest.raises(InputError) as err:
            windows(ds, **kw)  # refused at the call, before any shard is read
        assert err.value.field == path and "\n" not in str(err.value)
    with pytest.raises(InputError, match="add up to"):
        group_split(ds.cases, {"train": 0.5, "test": 0.4})


def peak_bytes(ds, batch_size: int) -> tuple[int, int]:
    """Peak traced bytes while streaming every window of ``ds`` (128 samples, hop 1), and the windows seen."""
    tracemalloc.start()
    try:
        n = 0
        for x, _ in windows(ds, CHANNELS, 128, 1, batch_size=batch_size):
            n += len(x)
            del x  # a consumer that keeps no batch: what stays is the loader's
        return tracemalloc.get_traced_memory()[1], n
    finally:
        tracemalloc.stop()


def test_streaming_memory_stays_flat_over_ten_times_the_data(built):
    one, ten = load_dataset(built / "one"), load_dataset(built / "ten")
    batch = 4 * window_count(SAMPLES, 128, 1)  # the windows of one shard (4 x 623): `one` is one batch
    batch_bytes = batch * len(CHANNELS) * 128 * 4  # float32
    peak_bytes(one, batch)  # first use: imports and caches out of the figures
    peak_one, n_one = peak_bytes(one, batch)
    peak_ten, n_ten = peak_bytes(ten, batch)
    assert (n_one, n_ten) == (batch, 10 * batch)
    assert peak_ten <= 1.2 * peak_one, (peak_one, peak_ten)
    # the measure sees the batches: holding every batch of `ten` costs its ten batches more
    tracemalloc.start()
    held = list(windows(ten, CHANNELS, 128, 1, batch_size=batch))
    held_peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert len(held) == 10 and held[0][0].nbytes == batch_bytes
    assert held_peak > peak_one + 9 * batch_bytes > 1.2 * peak_one, (peak_one, held_peak)


def test_torch_adapter_yields_the_same_windows(built):
    torch = pytest.importorskip("torch")
    from torch.utils.data import DataLoader

    from cmsim.ml.torch import WindowDataset

    ds = load_dataset(built / "ten")
    kw = {"split": "test", "label": "fault_severity", "shuffle": True, "seed": 9}
    expected = list(windows(ds, CHANNELS, 256, 200, batch_size=1000, **kw))
    x = np.concatenate([b[0] for b in expected])
    y = np.concatenate([b[1] for b in expected])
    data = WindowDataset(ds, CHANNELS, 256, 200, **kw)
    got = list(DataLoader(data, batch_size=32))
    gx = torch.cat([b[0] for b in got]).numpy()
    gy = torch.cat([b[1] for b in got]).numpy()
    assert gx.dtype == np.float32 and np.array_equal(gx, x) and np.array_equal(gy, y)
    text = WindowDataset(ds, CHANNELS, 256, 200, split="test")  # text labels come as strings
    items = list(text)
    assert len(items) == 20 * window_count(SAMPLES, 256, 200) and isinstance(items[0][1], str)
    # two loader workers read disjoint shards: every window once
    two = list(DataLoader(WindowDataset(ds, CHANNELS, 256, 200, split="test"), batch_size=None, num_workers=2))
    key = sorted(tuple(t[0].numpy()[0, :4]) for t in two)
    assert key == sorted(tuple(t[0].numpy()[0, :4]) for t in items)
    with pytest.raises(InputError):
        WindowDataset(ds, CHANNELS, 256, 0)


def test_import_cmsim_loads_neither_the_loaders_nor_torch():
    code = "import sys, cmsim; print('cmsim.ml' in sys.modules, 'torch' in sys.modules, 'datasets' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False", "False"]
