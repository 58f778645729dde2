"""Exports read back by other readers: HDF5 /features and MATLAB-safe names, v7.3 .mat files, WAV audio.

Every value is compared with the dataset's own records and tables as the reader returns them; the .mat
files are checked against MathWorks' published header layout (116 bytes of text, version 0x0200, 'IM')
and scipy's reading of it, the names against MATLAB's rule for identifiers (a letter, then letters,
digits and underscores, at most 63 characters).
"""

import json
import os
import re
import shutil
import time

import h5py
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.io import loadmat, wavfile
from scipy.io.matlab import matfile_version

from cmsim.cli import run
from cmsim.engine.matnames import matlab_name, matlab_names
from cmsim.engine.reader import load_dataset
from cmsim.engine.runner import generate
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.errors import InputError

SCENARIO = {
    "name": "exports",
    "seed": 5,
    "record": {"duration_s": 0.02, "settle_s": 0.01, "channels": ["housing_accel", "tacho"]},
    "sweep": {"torque_nm": [40.0, 100.0], "speed_rpm": [1000.0], "repeats": 2},
    "split": {"method": "none"},
    "faults": [{"type": "healthy"}, {"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0}],
}
RECORDS = 8
SAMPLES = round(0.02 * 75000)
CHANNEL = "accel_1b1_m_s2"
#: MATLAB's rule for a variable name (isvarname), with namelengthmax = 63
MATLAB_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("exports") / "ds"
    generate(scenario_from_mapping(SCENARIO), out, workers=1, progress=False, records_per_shard=3)
    return out


@pytest.fixture(scope="module")
def records(built):
    """{record_id: {channel: float32 samples}} as the reader returns them."""
    ds = load_dataset(built)
    out = {}
    for ids, arrays in ds.iter_records():
        for j, rid in enumerate(ids):
            out[rid] = {c: arrays[c][j] for c in arrays}
    return out


def cli(capsys, *args):
    code = run([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def utf16(data) -> str:
    return np.asarray(data, dtype="<u2").ravel().tobytes().decode("utf-16-le")


# -- names ------------------------------------------------------------------------------------------------------


def test_matlab_names_keep_valid_names_and_prefix_the_others():
    assert matlab_name("torque_nm") == "torque_nm"
    assert matlab_name("accel_1b1_m_s2__RMS") == "accel_1b1_m_s2__RMS"
    assert matlab_name("1b1_bpfo_hz") == "x1b1_bpfo_hz"
    assert matlab_name("a-b c") == "xa_b_c"
    assert matlab_name("_private") == "x_private"
    long = "a" * 64
    assert len(matlab_name(long)) == 63 and MATLAB_IDENTIFIER.fullmatch(matlab_name(long))


def test_matlab_names_stay_distinct_where_the_plain_rule_collides():
    names = matlab_names(["1b", "x1b", "a-b", "a+b", "a_b"])
    assert names["x1b"] == "x1b" and names["a_b"] == "a_b"  # valid names are never renamed
    assert len(set(names.values())) == 5
    assert all(MATLAB_IDENTIFIER.fullmatch(m) for m in names.values())


@settings(max_examples=300, deadline=None)
@given(st.lists(st.text(alphabet="ab1_-. x", min_size=1, max_size=70), min_size=1, max_size=12, unique=True))
def test_matlab_names_are_valid_and_injective(names):
    try:
        mapped = matlab_names(names)
    except InputError:  # a hash collision would be refused, never written; 6 hex digits make it vanishingly rare
        pytest.fail("collision")
    assert set(mapped) == set(names)
    assert len(set(mapped.values())) == len(names)
    assert all(MATLAB_IDENTIFIER.fullmatch(m) for m in mapped.values())


# -- HDF5 --------------------------------------------------------------------------------------------------------


def test_hdf5_holds_the_features_under_matlab_names_with_units(built, tmp_path, capsys):
    out = tmp_path / "d.h5"
    assert cli(capsys, "export", built, "-o", out)[0] == 0
    ds = load_dataset(built)
    features = ds.features.sort_values("record_id").reset_index(drop=True)
    with h5py.File(out) as h5:
        grp = h5["features"]
        assert len(grp) == features.shape[1]
        by_original = {d.attrs["original_name"]: d for d in grp.values()}
        assert set(by_original) == set(features.columns)
        for name in grp:
            assert MATLAB_IDENTIFIER.fullmatch(name), name
        for col in features.columns:
            got = by_original[col][:]
            want = features[col].to_numpy()
            if want.dtype.kind in "fi":
                np.testing.assert_array_equal(got, want)
            elif want.dtype == bool:
                np.testing.assert_array_equal(got, want.astype(np.int8))
            else:
                assert [g.decode() if isinstance(g, bytes) else g for g in got] == list(want)
        # a digit-led name: prefixed, the original kept; units: a signal's RMS has the signal's unit
        assert grp["x1b1_bpfo_hz"].attrs["original_name"] == "1b1_bpfo_hz"
        assert grp["x1b1_bpfo_hz"].attrs["unit"] == "Hz"
        assert grp[f"{CHANNEL}__RMS"].attrs["unit"] == ds.units[CHANNEL] == "m/s^2"
        assert grp[f"{CHANNEL}__Kurtosis"].attrs["unit"] == "1"
        assert grp["torque_nm"].attrs["unit"] == "N m"
        assert "x1b1_bpfo_hz" in h5["cases"] and "1b1_bpfo_hz" not in h5["cases"]
        for name in h5["channels"]:
            assert MATLAB_IDENTIFIER.fullmatch(name)


# -- MATLAB v7.3 ---------------------------------------------------------------------------------------------


def test_mat_files_one_per_record_with_matlab_header_and_values(built, records, tmp_path, capsys):
    out = tmp_path / "mat"
    code, text, err = cli(capsys, "export", built, "--to", "mat", "-o", out)
    assert code == 0, err
    ds = load_dataset(built)
    cases = ds.cases.set_index("record_id")
    features = ds.features.set_index("record_id")
    mats = sorted(p for p in out.iterdir() if p.suffix == ".mat")
    assert len(mats) == RECORDS
    assert {p.stem for p in mats} == set(records)
    for path in mats:
        raw = path.read_bytes()
        # MAT-file header: text in the first 116 bytes, version 0x0200 and 'IM' at 124..128, HDF5 at 512
        assert raw[:19] == b"MATLAB 7.3 MAT-file" and b"HDF5 schema 1.00" in raw[:116]
        assert raw[124:128] == b"\x00\x02IM" and raw[512:520] == b"\x89HDF\r\n\x1a\n"
        assert matfile_version(str(path)) == (2, 0)
        with pytest.raises(NotImplementedError):  # scipy reads v4-v7 only and says v7.3 is HDF5
            loadmat(str(path))
        rid = path.stem
        with h5py.File(path) as h5:
            for c in ds.channels:
                d = h5[c]
                assert d.attrs["MATLAB_class"] == b"single" and d.attrs["unit"] == ds.units[c]
                assert d.shape == (1, SAMPLES)  # MATLAB: samples x 1, stored transposed
                np.testing.assert_array_equal(d[0], records[rid][c])
            assert h5["sample_rate_hz"][0, 0] == 75000.0 and h5["sample_rate_hz"].attrs["MATLAB_class"] == b"double"
            assert h5["torque_nm"][0, 0] == cases.at[rid, "torque_nm"]
            assert h5["fault_severity"][0, 0] == cases.at[rid, "fault_severity"]
            assert h5["repeat"].attrs["MATLAB_class"] == b"int64" and h5["repeat"][0, 0] == cases.at[rid, "repeat"]
            ft = h5["fault_type"]
            assert ft.attrs["MATLAB_class"] == b"char" and ft.shape[1] == 1
            assert utf16(ft[:]) == cases.at[rid, "fault_type"]
            assert utf16(h5["record_id"][:]) == rid
            assert h5["is_compound"].attrs["MATLAB_class"] == b"logical"
            assert bool(h5["is_compound"][0, 0]) == bool(cases.at[rid, "is_compound"])
            assert h5["x1b1_bpfo_hz"][0, 0] == cases.at[rid, "1b1_bpfo_hz"]
            assert h5["x1b1_bpfo_hz"].attrs["original_name"] == "1b1_bpfo_hz"
            assert h5[f"{CHANNEL}__RMS"][0, 0] == features.at[rid, f"{CHANNEL}__RMS"]
            empty = h5["torque_profile_parameters"]  # '' in MATLAB: its dimensions, flagged empty
            assert cases.at[rid, "torque_profile_parameters"] == ""
            assert empty.attrs["MATLAB_empty"] == 1 and list(empty[:]) == [0, 0]
            for name in h5:
                assert MATLAB_IDENTIFIER.fullmatch(name), name
                assert "MATLAB_class" in h5[name].attrs
    index = (out / "index.csv").read_text().splitlines()
    assert len(index) == RECORDS + 1 and index[0].startswith("file,record_id,fault_type")


def test_mat_export_of_chosen_channels(built, records, tmp_path, capsys):
    out = tmp_path / "mat"
    assert cli(capsys, "export", built, "--to", "mat", "-o", out, "--channel", "tacho1")[0] == 0
    with h5py.File(next(out.glob("*.mat"))) as h5:
        assert "tacho1" in h5 and CHANNEL not in h5


# -- WAV ---------------------------------------------------------------------------------------------------------


def test_wav_reads_back_as_the_channel_over_its_scale(built, records, tmp_path, capsys):
    out = tmp_path / "wav"
    code, text, err = cli(capsys, "export", built, "--to", "wav", "-o", out, "--channel", CHANNEL)
    assert code == 0, err
    peak = max(float(np.max(np.abs(r[CHANNEL]))) for r in records.values())
    marker = json.loads((out / ".cmsim-export").read_text())
    assert marker["scale"] == peak and marker["unit"] == "m/s^2"
    loudest = 0.0
    for rid, rec in records.items():
        rate, data = wavfile.read(out / f"{rid}.wav")
        assert rate == 75000 and data.dtype == np.float32 and data.shape == (SAMPLES,)
        np.testing.assert_allclose(data.astype(np.float64) * peak, rec[CHANNEL], rtol=1e-6, atol=peak * 1e-7)
        loudest = max(loudest, float(np.max(np.abs(data))))
    assert loudest == 1.0  # the loudest record reaches full scale, none goes over


def test_wav_takes_one_channel(built, tmp_path, capsys):
    code, _, err = cli(capsys, "export", built, "--to", "wav", "-o", tmp_path / "w", "--channel", "a", "--channel", "b")
    assert code == 2 and "one channel" in err and len(err.strip().splitlines()) == 1
    code, _, err = cli(capsys, "export", built, "--to", "wav", "-o", tmp_path / "w", "--channel", "nope")
    assert code == 2 and "'nope' is not in the dataset" in err
    assert not (tmp_path / "w").exists() and os.listdir(tmp_path) == []


# -- folders: whole or nothing, never over foreign files -------------------------------------------------------


@pytest.mark.parametrize("fmt", ["mat", "wav"])
def test_folder_export_refusals_are_one_line(built, tmp_path, capsys, fmt):
    code, _, err = cli(capsys, "export", built, "--to", fmt)
    assert code == 2 and "needs -o FOLDER" in err
    code, _, err = cli(capsys, "export", built, "--to", fmt, "-o", built / "inside")
    assert code == 2 and "inside the dataset directory" in err and not (built / "inside").exists()
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    code, _, err = cli(capsys, "export", built, "--to", fmt, "-o", foreign)
    assert code == 2 and "cmsim did not write" in err and len(err.strip().splitlines()) == 1
    assert os.listdir(foreign) == ["notes.txt"]
    code, _, err = cli(capsys, "export", built, "--to", fmt, "-o", tmp_path / "no" / "such")
    assert code == 2 and "does not exist" in err


def test_hdf5_takes_no_channel_option(built, tmp_path, capsys):
    code, _, err = cli(capsys, "export", built, "-o", tmp_path / "d.h5", "--channel", CHANNEL)
    assert code == 2 and "--to mat and --to wav only" in err and not (tmp_path / "d.h5").exists()


def test_an_earlier_export_is_replaced_and_an_empty_folder_filled(built, tmp_path, capsys):
    out = tmp_path / "wav"
    out.mkdir()
    assert cli(capsys, "export", built, "--to", "wav", "-o", out)[0] == 0
    first = sorted(os.listdir(out))
    assert len(first) == RECORDS + 2  # the records, index.csv and the marker
    assert cli(capsys, "export", built, "--to", "wav", "-o", out, "--channel", "tacho1")[0] == 0
    assert sorted(os.listdir(out)) == first
    assert json.loads((out / ".cmsim-export").read_text())["channel"] == "tacho1"
    assert sorted(os.listdir(tmp_path)) == ["wav"]  # no temporary or old folder left beside it
    # the earlier export turned foreign by an added file is not replaced
    (out / "extra.txt").write_text("added")
    assert cli(capsys, "export", built, "--to", "mat", "-o", out)[0] == 2
    assert (out / "extra.txt").exists() and not list(out.glob("*.mat"))


def test_a_failed_export_leaves_nothing(built, tmp_path, monkeypatch, capsys):
    from cmsim.engine import export_files

    real, calls = export_files._write_mat, []

    def failing(*args, **kw):
        calls.append(1)
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return real(*args, **kw)

    monkeypatch.setattr(export_files, "_write_mat", failing)
    with pytest.raises(OSError):
        export_files.export_mat(built, tmp_path / "mat")
    assert len(calls) == 3 and os.listdir(tmp_path) == []


def test_a_damaged_dataset_is_refused_before_any_folder(built, tmp_path, capsys):
    copy = tmp_path / "ds"
    shutil.copytree(built, copy)
    shard = sorted((copy / "records").iterdir())[0]
    raw = bytearray(shard.read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    shard.write_bytes(bytes(raw))
    for fmt in ("mat", "wav"):
        code, _, err = cli(capsys, "export", copy, "--to", fmt, "-o", tmp_path / fmt)
        assert code == 1 and "SHA-256" in err
        assert not (tmp_path / fmt).exists()
    assert sorted(os.listdir(tmp_path)) == ["ds"]


def test_a_killed_exports_temporaries_are_removed_by_the_next_once_stale(built, tmp_path, capsys):
    old = time.time() - 2 * 3600
    stale = tmp_path / ".wav.abcd1234.tmp"
    fresh = tmp_path / ".wav.efgh5678.tmp"
    foreign = tmp_path / ".wav.ijkl9012.tmp"
    moved = tmp_path / ".wav.mnop3456.old"
    for folder in (stale, fresh, foreign):
        folder.mkdir()
        (folder / "a-0000.wav").write_bytes(b"partial")
    (foreign / "notes.txt").write_text("mine")
    (moved / "export").mkdir(parents=True)
    (moved / "export" / "index.csv").write_text("file\n")
    for folder in (stale, foreign, moved):
        os.utime(folder, (old, old))
    assert cli(capsys, "export", built, "--to", "wav", "-o", tmp_path / "wav")[0] == 0
    assert sorted(os.listdir(tmp_path)) == sorted(["wav", fresh.name, foreign.name])
    assert (foreign / "notes.txt").exists() and (fresh / "a-0000.wav").exists()
