"""``cmsim cache info|clear``: what the table and FE caches hold, and a clear that removes only their files.

The cache is filled through :func:`cmsim.io.table_cache.cached_table` itself (real entries), its
files' ages set with ``os.utime``; sizes are compared with ``os.stat`` of the files, and a clear
with the files left on disk.
"""

import json
import os
import time

import numpy as np
import pytest

from cmsim.cli import run
from cmsim.io import table_cache
from cmsim.io.table_cache import cache_entries, cached_table, clear_cache

DAY = 86400.0


def cli(capsys, *args):
    code = run([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def _store(folder, value: float, kind: str) -> tuple[np.ndarray, bool]:
    def compute():
        return np.full(1000, value)

    return cached_table(
        {"value": value},
        compute,
        lambda a: ({"a": a}, {}),
        lambda arrays, meta: arrays["a"],
        folder=folder,
        kind=kind,
    )


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A cache folder with 3 mesh tables (1, 10 and 40 days old), 2 influence tensors (fresh and 5 days
    old), temporaries of interrupted writes (fresh and 2 days old) and files the cache never wrote."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("CMSIM_CACHE_DIR", str(folder))
    now = time.time()
    ages, entries = {}, {"mesh_tables": [], "influence": []}
    for value, kind, age in [(1.0, "mesh_tables", 1), (2.0, "mesh_tables", 10), (3.0, "mesh_tables", 40)]:
        _store(folder, value, kind)
        ages[value] = (kind, age)
    _store(folder, 4.0, "influence")
    _store(folder, 5.0, "influence")
    ages[4.0], ages[5.0] = ("influence", 0), ("influence", 5)
    for value, (kind, age) in ages.items():
        key = table_cache.table_key({"value": value})
        path = folder / kind / f"{key}.npz"
        os.utime(path, (now - age * DAY, now - age * DAY))
        entries[kind].append(path)
    key = "0" * 64
    fresh_tmp = folder / "mesh_tables" / f".{key}.npz.abcd1234.tmp"
    old_tmp = folder / "mesh_tables" / f".{key}.npz.zzzz9999.tmp"
    for p in (fresh_tmp, old_tmp):
        p.write_bytes(b"partial")
    os.utime(old_tmp, (now - 2 * DAY, now - 2 * DAY))
    outside = tmp_path / "outside.npz"
    outside.write_bytes(b"not the cache's")
    foreign = [
        folder / "mesh_tables" / "README.txt",
        folder / "mesh_tables" / "table.npz",
        folder / "influence" / ("a" * 64 + ".npy"),
        folder / "notes.npz",
    ]
    for p in foreign:
        p.write_bytes(b"someone else's")
        os.utime(p, (now - 90 * DAY, now - 90 * DAY))
    link = folder / "influence" / ("b" * 64 + ".npz")
    link.symlink_to(outside)
    (folder / "numba").mkdir()
    (folder / "numba" / ("c" * 64 + ".npz")).write_bytes(b"kernels")
    return {
        "folder": folder,
        "ages": ages,
        "entries": entries,
        "temporaries": (fresh_tmp, old_tmp),
        "foreign": [*foreign, link, outside, folder / "numba" / ("c" * 64 + ".npz")],
    }


def _sizes(paths):
    return sum(os.stat(p).st_size for p in paths)


def test_info_counts_sizes_and_ages(cache, capsys):
    code, out, err = cli(capsys, "cache", "info", "--json")
    assert code == 0, err
    info = json.loads(out)
    assert info["folder"] == str(cache["folder"])
    mesh, influence = info["parts"]["mesh_tables"], info["parts"]["influence"]
    assert mesh["entries"] == 3 and influence["entries"] == 2
    assert mesh["temporaries"] == 2 and influence["temporaries"] == 0
    assert mesh["size_bytes"] == _sizes(cache["entries"]["mesh_tables"])
    assert influence["size_bytes"] == _sizes(cache["entries"]["influence"])
    assert mesh["oldest_days"] == pytest.approx(40, abs=0.01) and mesh["newest_days"] == pytest.approx(1, abs=0.01)
    assert influence["oldest_days"] == pytest.approx(5, abs=0.01)
    code, out, _ = cli(capsys, "cache", "info")
    assert code == 0 and "mesh_tables: 3 entries" in out and "influence: 2 entries" in out


def test_clear_older_than_removes_only_old_entries_of_the_cache(cache, capsys):
    code, out, err = cli(capsys, "cache", "clear", "--older-than", "7")
    assert code == 0, err
    assert "removed 2 files" in out  # the 10- and 40-day tables
    left = {(e.kind, round((time.time() - e.mtime_s) / DAY)) for e in cache_entries(cache["folder"]) if not e.temporary}
    assert left == {("mesh_tables", 1), ("influence", 0), ("influence", 5)}
    fresh_tmp, old_tmp = cache["temporaries"]
    assert fresh_tmp.exists() and old_tmp.exists()  # temporaries too only when older than asked
    assert all(os.path.lexists(p) for p in cache["foreign"])


def test_clear_all_then_a_reader_recomputes(cache, capsys):
    folder = cache["folder"]
    assert _store(folder, 1.0, "mesh_tables")[1] is True  # a hit before the clear
    assert cli(capsys, "cache", "clear")[0] == 0
    assert [e for e in cache_entries(folder) if not e.temporary] == []
    fresh_tmp, old_tmp = cache["temporaries"]
    assert fresh_tmp.exists() and not old_tmp.exists()  # a write under way (younger than an hour) is left alone
    assert all(os.path.lexists(p) for p in cache["foreign"])
    table, hit = _store(folder, 1.0, "mesh_tables")
    assert hit is False and np.array_equal(table, np.full(1000, 1.0))
    assert _store(folder, 1.0, "mesh_tables")[1] is True


def test_a_reader_holding_an_entry_open_keeps_reading_it(cache):
    folder = cache["folder"]
    key = table_cache.table_key({"value": 2.0})
    with open(folder / "mesh_tables" / f"{key}.npz", "rb") as fh:
        clear_cache(folder)
        with np.load(fh) as data:
            assert np.array_equal(data["a"], np.full(1000, 2.0))


def test_an_entry_removed_between_check_and_read_is_a_miss(cache, monkeypatch):
    folder = cache["folder"]
    real = table_cache._read

    def racing(path, key):
        clear_cache(folder)  # a clear by another process lands between exists() and the read
        return real(path, key)

    monkeypatch.setattr(table_cache, "_read", racing)
    table, hit = _store(folder, 3.0, "mesh_tables")
    assert hit is False and np.array_equal(table, np.full(1000, 3.0))


def test_cache_command_errors_are_one_line(cache, monkeypatch, capsys):
    for bad in ("-1", "nan", "inf"):
        code, _, err = cli(capsys, "cache", "clear", "--older-than", bad)
        assert code == 2 and "--older-than" in err and len(err.strip().splitlines()) == 1
    assert len([e for e in cache_entries(cache["folder"]) if not e.temporary]) == 5
    monkeypatch.setenv("CMSIM_CACHE_DIR", "")
    code, _, err = cli(capsys, "cache", "info")
    assert code == 2 and "cache is off" in err


def test_an_empty_or_missing_cache(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("CMSIM_CACHE_DIR", str(tmp_path / "none"))
    code, out, _ = cli(capsys, "cache", "info", "--json")
    assert code == 0 and json.loads(out)["parts"]["mesh_tables"]["entries"] == 0
    code, out, _ = cli(capsys, "cache", "clear")
    assert code == 0 and "removed 0 files" in out and not (tmp_path / "none").exists()
