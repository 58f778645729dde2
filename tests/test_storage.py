"""Datasets on object storage: a real S3-compatible server (moto's server mode) on loopback.

Everything is compared with a local run of the same scenario: generating to ``s3://`` must give the
same bytes, every reader must work on the URL, verify must catch a changed object, a killed run must
resume to the same bytes, and a Dask cluster whose workers cannot see the driver's disk must write
either to the bucket or, with ``collect``, through the driver.
"""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_helpers import cmsim
from test_dataset import SMALL, _to_toml, small, tree_bytes

from cmsim.engine.reader import load_dataset
from cmsim.engine.runner import generate
from cmsim.engine.verify import verify_dataset
from cmsim.errors import InputError

moto_server = pytest.importorskip("moto.server")
boto3 = pytest.importorskip("boto3")
pytest.importorskip("s3fs")

BUCKET = "cmsim-test"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def s3(tmp_path_factory):
    """A moto S3 server on 127.0.0.1 for this module, its endpoint in the environment (the endpoint in
    CMSIM_STORAGE_OPTIONS, the credentials in AWS_*), and a boto3 client of it; stopped at the end."""
    port = _free_port()
    server = moto_server.ThreadedMotoServer(ip_address="127.0.0.1", port=port, verbose=False)
    server.start()
    endpoint = f"http://127.0.0.1:{port}"
    env = {
        "AWS_ACCESS_KEY_ID": "testing",
        "AWS_SECRET_ACCESS_KEY": "testing",
        "AWS_DEFAULT_REGION": "us-east-1",
        "CMSIM_STORAGE_OPTIONS": json.dumps({"endpoint_url": endpoint}),
    }
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    client = boto3.client("s3", endpoint_url=endpoint, region_name="us-east-1")
    client.create_bucket(Bucket=BUCKET)
    try:
        yield client
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        server.stop()


def s3_tree(client, prefix: str) -> dict:
    """key (relative to prefix) -> bytes of every object below ``prefix``, the journal left out."""
    out = {}
    for page in client.get_paginator("list_objects_v2").paginate(Bucket=BUCKET, Prefix=prefix + "/"):
        for obj in page.get("Contents", []):
            rel = obj["Key"][len(prefix) + 1 :]
            if not rel.startswith(".work/"):
                out[rel] = client.get_object(Bucket=BUCKET, Key=obj["Key"])["Body"].read()
    return out


def keys(client, prefix: str) -> list[str]:
    found = []
    for page in client.get_paginator("list_objects_v2").paginate(Bucket=BUCKET, Prefix=prefix + "/"):
        found += [o["Key"][len(prefix) + 1 :] for o in page.get("Contents", [])]
    return sorted(found)


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "ds"
    generate(small(), out, workers=1, progress=False, records_per_shard=2)
    return out


@pytest.fixture(scope="module")
def on_s3(s3, local):
    url = f"s3://{BUCKET}/runs/small"
    result = generate(small(), url, workers=1, progress=False, records_per_shard=2)
    assert result.records == 8 and result.shards == 4
    return url


def test_generate_to_s3_gives_the_bytes_of_a_local_run(s3, local, on_s3):
    remote = s3_tree(s3, "runs/small")
    here = tree_bytes(local)
    # the records shards, cases, features, manifest and marker: byte for byte
    assert sorted(remote) == sorted(here)
    assert {"cases.parquet", "features.parquet", "manifest.json", "records/part-00000.parquet"} <= set(remote)
    assert all(remote[k] == here[k] for k in here)
    # the journal is there too, and no temporary key: every key is one the layout names
    assert [k for k in keys(s3, "runs/small") if k.startswith(".work/")] == [
        ".work/features-00000.parquet",
        ".work/features-00001.parquet",
        ".work/features-00002.parquet",
        ".work/features-00003.parquet",
        ".work/scenario.json",
        ".work/shard-00000.json",
        ".work/shard-00001.json",
        ".work/shard-00002.json",
        ".work/shard-00003.json",
    ]


def test_a_second_run_on_s3_resumes_every_shard(s3, on_s3):
    result = generate(small(), on_s3, workers=1, progress=False, records_per_shard=2)
    assert result.skipped_shards == 4


def test_readers_work_on_the_s3_url(s3, local, on_s3, tmp_path):
    assert verify_dataset(on_s3) == []
    ds, ref = load_dataset(on_s3), load_dataset(local)
    assert str(ds.path) == on_s3 and ds.manifest == ref.manifest
    name = ds.channels[0]
    ids, x = ds.channel(name)
    ids_ref, x_ref = ref.channel(name)
    assert ids == ids_ref and x.shape == (8, 4500) and np.array_equal(x, x_ref)
    assert ds.features.equals(ref.features)

    done = cmsim("verify", on_s3)
    assert done.returncode == 0 and done.stdout.strip() == f"{on_s3}: ok", done.stderr
    info = cmsim("info", on_s3, "--json")
    assert info.returncode == 0, info.stderr
    summary = json.loads(info.stdout)
    local_info = json.loads(cmsim("info", str(local), "--json").stdout)
    assert summary == local_info and summary["records"] == 8
    png = tmp_path / "spectrum.png"
    plotted = cmsim("plot", on_s3, "--kind", "spectrum", "-o", str(png))
    assert plotted.returncode == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", plotted.stderr
    h5 = tmp_path / "small.h5"
    exported = cmsim("export", on_s3, "-o", str(h5))
    assert exported.returncode == 0 and h5.stat().st_size > 0, exported.stderr
    refused = cmsim("export", on_s3)
    assert refused.returncode == 2 and "-o" in refused.stderr and len(refused.stderr.strip().splitlines()) == 1
    for where, folder in ((on_s3, "thr_s3"), (str(local), "thr_local")):
        limits = cmsim(
            "thresholds", where, "--feature", "accel_1b1_m_s2__RMS", "--min-records", "2", "-o", str(tmp_path / folder)
        )
        assert limits.returncode == 0, limits.stderr
    assert pd.read_parquet(tmp_path / "thr_s3" / "levels.parquet").equals(
        pd.read_parquet(tmp_path / "thr_local" / "levels.parquet")
    )
    # a healthy-only dataset: classify reads the features from the bucket and refuses them as it does locally
    classified, classified_here = cmsim("classify", on_s3, "--json"), cmsim("classify", str(local), "--json")
    assert classified.returncode == classified_here.returncode == 2
    assert classified.stderr == classified_here.stderr and "two classes" in classified.stderr


def test_features_are_recomputed_on_s3(s3, on_s3):
    _copy_prefix(s3, "runs/small", "runs/recomputed")
    url = f"s3://{BUCKET}/runs/recomputed"
    done = cmsim("features", url)
    assert done.returncode == 0 and f"{url}/features.parquet" in done.stdout, done.stderr
    assert verify_dataset(url) == []
    assert load_dataset(url).features.equals(load_dataset(on_s3).features)


def test_storage_options_on_the_command_line(s3, on_s3):
    endpoint = json.loads(os.environ["CMSIM_STORAGE_OPTIONS"])["endpoint_url"]
    env = {k: v for k, v in os.environ.items() if k != "CMSIM_STORAGE_OPTIONS"}
    done = subprocess.run(
        [sys.executable, "-m", "cmsim", "verify", on_s3, "--storage-options", json.dumps({"endpoint_url": endpoint})],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    bad = cmsim("info", on_s3, "--storage-options", "[1]")
    assert bad.returncode == 2 and "--storage-options" in bad.stderr and "JSON object" in bad.stderr


def _copy_prefix(client, src: str, dst: str) -> None:
    for rel in keys(client, src):
        client.copy_object(Bucket=BUCKET, Key=f"{dst}/{rel}", CopySource={"Bucket": BUCKET, "Key": f"{src}/{rel}"})


def test_verify_catches_a_changed_object_and_a_foreign_key(s3, on_s3):
    _copy_prefix(s3, "runs/small", "runs/changed")
    url = f"s3://{BUCKET}/runs/changed"
    assert verify_dataset(url) == []
    key = "runs/changed/records/part-00001.parquet"
    data = bytearray(s3.get_object(Bucket=BUCKET, Key=key)["Body"].read())
    data[len(data) // 2] ^= 0x01
    s3.put_object(Bucket=BUCKET, Key=key, Body=bytes(data))
    s3.put_object(Bucket=BUCKET, Key="runs/changed/notes.txt", Body=b"mine")
    problems = verify_dataset(url)
    assert "records/part-00001.parquet: SHA-256 differs from the manifest" in problems
    assert any(p.startswith("notes.txt:") for p in problems)
    done = cmsim("verify", url)
    assert done.returncode == 1 and "part-00001" in done.stderr
    # a prefix holding a key cmsim did not write is refused, --force or not, and the key stays
    with pytest.raises(InputError, match="notes.txt"):
        generate(small(), url, workers=1, progress=False, records_per_shard=2, force=True)
    assert "notes.txt" in keys(s3, "runs/changed")


def test_force_on_s3_removes_only_the_layouts_keys(s3, local):
    _copy_prefix(s3, "runs/small", "runs/forced")
    url = f"s3://{BUCKET}/runs/forced"
    other = small(seed=12)
    with pytest.raises(InputError, match="another scenario"):
        generate(other, url, workers=1, progress=False, records_per_shard=2)
    generate(other, url, workers=1, progress=False, records_per_shard=2, force=True)
    assert verify_dataset(url) == []
    assert load_dataset(url).manifest["root_seed"] == 12


def test_a_non_empty_foreign_prefix_is_refused_in_one_line(s3):
    s3.put_object(Bucket=BUCKET, Key="foreign/data.csv", Body=b"1,2\n")
    with pytest.raises(InputError, match="not a cmsim dataset") as err:
        generate(small(), f"s3://{BUCKET}/foreign", workers=1, progress=False, records_per_shard=2, force=True)
    assert "\n" not in str(err.value)
    assert keys(s3, "foreign") == ["data.csv"]


BIGGER = {**SMALL, "name": "bigger", "sweep": {**SMALL["sweep"], "repeats": 5}}


@pytest.mark.slow
def test_sigkill_mid_run_then_resume_on_s3_gives_the_local_bytes(s3, tmp_path):
    """Two pool workers write to the bucket; the driver is killed once a shard's journal entry is there."""
    scenario_path = tmp_path / "bigger.toml"
    scenario_path.write_text(_to_toml(json.loads(json.dumps(BIGGER))))
    reference = tmp_path / "local"
    generate(
        small(**{k: BIGGER[k] for k in ("name", "sweep")}), reference, workers=1, progress=False, records_per_shard=1
    )
    url = f"s3://{BUCKET}/killed"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "cmsim",
            "generate",
            str(scenario_path),
            "-o",
            url,
            "--workers",
            "2",
            "--records-per-shard",
            "1",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        deadline = time.time() + 300
        while time.time() < deadline and not any(k.startswith(".work/shard-") for k in keys(s3, "killed")):
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=60)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
    after_kill = keys(s3, "killed")
    journal = [k for k in after_kill if k.startswith(".work/shard-")]
    assert 1 <= len(journal) < 20 and "manifest.json" not in after_kill  # killed mid-run
    from cmsim.io.layout import foreign_entries
    from cmsim.io.storage import as_location

    assert foreign_entries(as_location(url)) == []  # no temporary key, nothing outside the layout
    result = generate(
        small(**{k: BIGGER[k] for k in ("name", "sweep")}), url, workers=2, progress=False, records_per_shard=1
    )
    assert result.skipped_shards >= len(journal) and result.records == 20
    assert verify_dataset(url) == []
    assert s3_tree(s3, "killed") == tree_bytes(reference)


# -- Dask without a shared disk -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A LocalCluster of two worker processes, each in a working directory of its own; the driver's
    temporary directories are not theirs."""
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
        ) as c,
        distributed.Client(c) as client,
    ):
        for i, worker in enumerate(sorted(client.scheduler_info()["workers"])):
            home = tmp_path_factory.mktemp(f"worker{i}")
            client.run(os.chdir, str(home), workers=[worker])
        cwds = client.run(os.getcwd)
        assert len(set(cwds.values())) == 2 and os.getcwd() not in cwds.values()
        yield c


@pytest.mark.slow
def test_dask_workers_write_straight_to_s3(s3, local, cluster):
    url = f"s3://{BUCKET}/dask"
    generate(small(), url, scheduler=cluster.scheduler_address, progress=False, records_per_shard=2)
    assert s3_tree(s3, "dask") == tree_bytes(local)


@pytest.mark.slow
def test_collect_streams_the_shards_to_the_driver(local, cluster, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    seen = []
    generate(
        small(),
        "collected",  # relative: the driver's folder, which the workers' working directories are not
        scheduler=cluster.scheduler_address,
        progress=False,
        records_per_shard=2,
        collect=True,
        on_shard=lambda e: seen.append(e["shard"]),
    )
    assert tree_bytes(tmp_path / "collected") == tree_bytes(local)
    assert sorted(seen) == [0, 1, 2, 3]  # progress per shard, as on a pool
    assert verify_dataset(tmp_path / "collected") == []


@pytest.mark.slow
def test_a_remote_cluster_with_a_local_path_is_refused_in_one_line(cluster, tmp_path, monkeypatch):
    from cmsim.cli import run
    from cmsim.engine import runner

    # the scheduler reports a worker on another machine (an address only: nothing is sent to it)
    real = runner.worker_addresses
    monkeypatch.setattr(runner, "worker_addresses", lambda client: [*real(client), "tcp://10.1.2.3:40123"])
    scenario_path = tmp_path / "s.toml"
    scenario_path.write_text(_to_toml(json.loads(json.dumps(SMALL))))
    out = tmp_path / "ds"
    args = ["generate", str(scenario_path), "-o", str(out), "--scheduler", cluster.scheduler_address]
    code = run(args)
    assert code == 2 and not out.exists()
    with pytest.raises(InputError, match="10.1.2.3:40123") as err:
        generate(small(), out, scheduler=cluster.scheduler_address, progress=False, records_per_shard=2)
    message = str(err.value)
    assert "\n" not in message and "--collect" in message and "s3://" in message
    assert not out.exists()


def test_collect_without_a_scheduler_is_refused(tmp_path):
    with pytest.raises(InputError, match="--collect"):
        generate(small(), tmp_path / "ds", collect=True, progress=False)
    assert not (tmp_path / "ds").exists()


def test_locations():
    from cmsim.io.storage import ObjectPath, as_location

    assert as_location("datasets/x") == Path("datasets/x")
    assert as_location("file:///tmp/x") == Path("/tmp/x")
    loc = as_location("s3://bucket/a/b/", {"anon": True})
    assert isinstance(loc, ObjectPath) and str(loc) == "s3://bucket/a/b" and loc.name == "b"
    assert str(loc / "records/part-00000.parquet") == "s3://bucket/a/b/records/part-00000.parquet"
    with pytest.raises(InputError, match="no bucket"):
        as_location("s3://")


def test_a_memory_dataset_is_generated_in_process_and_reads_back(local):
    import fsspec

    url = "memory://cmsim-test/small"
    generate(small(), url, workers=2, progress=False, records_per_shard=2)
    fs = fsspec.filesystem("memory")
    stored = {k.split("/small/", 1)[1]: fs.cat_file(k) for k in fs.find("/cmsim-test/small")}
    assert {k: v for k, v in stored.items() if not k.startswith(".work/")} == tree_bytes(local)
    assert verify_dataset(url) == []
    fs.rm("/cmsim-test", recursive=True)


def test_force_on_s3_removes_only_the_keys_the_journal_lists(s3, on_s3, capsys):
    """A shard a killed run wrote before its journal entry (here: ``part-00009``, named like a shard, listed by
    no entry) is left alone and reported; every key the journal and the fixed names list is removed."""
    _copy_prefix(s3, "runs/small", "runs/unlisted")
    s3.put_object(Bucket=BUCKET, Key="runs/unlisted/records/part-00009.parquet", Body=b"an unlisted shard")
    s3.put_object(Bucket=BUCKET, Key="runs/unlisted/.work/features-00009.parquet", Body=b"its rows")
    url = f"s3://{BUCKET}/runs/unlisted"
    from cmsim.io.storage import as_location, listed_keys

    listed = listed_keys(as_location(url))
    assert "records/part-00009.parquet" not in listed and ".work/features-00009.parquet" not in listed
    assert {"records/part-00003.parquet", ".work/shard-00003.json", ".work/features-00003.parquet"} <= listed
    assert {"manifest.json", "cases.parquet", "features.parquet", ".cmsim-dataset", ".work/scenario.json"} <= listed
    # a run of another scenario with one shard: what it does not rewrite shows what force removed
    other = small(seed=13)
    capsys.readouterr()
    result = generate(other, url, workers=1, progress=False, records_per_shard=8, force=True)
    assert result.shards == 1
    left = keys(s3, "runs/unlisted")
    assert "records/part-00009.parquet" in left and ".work/features-00009.parquet" in left
    assert s3.get_object(Bucket=BUCKET, Key="runs/unlisted/records/part-00009.parquet")["Body"].read() == (
        b"an unlisted shard"
    )
    # the old run's listed shards 1-3 and their journal are gone; shard 0 is the new run's
    for k in (1, 2, 3):
        assert f"records/part-{k:05d}.parquet" not in left and f".work/shard-{k:05d}.json" not in left
    manifest = json.loads(s3.get_object(Bucket=BUCKET, Key="runs/unlisted/manifest.json")["Body"].read())
    assert manifest["root_seed"] == 13
    # the key left alone is not hidden: verify names it until it is removed by hand
    assert "records/part-00009.parquet: present but not listed in the manifest" in verify_dataset(url)
    err = capsys.readouterr().err
    assert "2 key(s)" in err and "records/part-00009.parquet" in err and len(err.strip().splitlines()) == 1


@pytest.fixture
def apart(s3, tmp_path_factory):
    """A LocalCluster-like cluster of two worker processes, each with its own local directory, working
    directory and TMPDIR, none of them the driver's; closed at the end (no process left)."""
    distributed = pytest.importorskip("distributed")
    homes = [tmp_path_factory.mktemp(f"apart{i}") for i in range(2)]
    workers = {
        i: {
            "cls": distributed.Nanny,
            "options": {"nthreads": 1, "local_directory": str(h), "env": {"TMPDIR": str(h)}, "host": "127.0.0.1"},
        }
        for i, h in enumerate(homes)
    }
    scheduler = {"cls": distributed.Scheduler, "options": {"host": "127.0.0.1", "dashboard_address": None}}
    with distributed.SpecCluster(scheduler=scheduler, workers=workers) as c, distributed.Client(c) as client:
        client.wait_for_workers(2)
        pids = []
        for worker, home in zip(sorted(client.scheduler_info()["workers"]), homes, strict=True):
            client.run(os.chdir, str(home), workers=[worker])
            pids.append(client.run(os.getpid, workers=[worker])[worker])
        cwds = client.run(os.getcwd)
        assert len(set(cwds.values())) == 2 and os.getcwd() not in cwds.values()
        assert set(client.run(lambda: os.environ["TMPDIR"]).values()) == {str(h) for h in homes}
        yield c, client
    for pid in pids:  # the workers are gone with the cluster
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


@pytest.mark.slow
def test_dask_driver_killed_then_resumed_on_s3_gives_the_local_bytes(s3, apart, tmp_path):
    cluster, client = apart
    scenario_path = tmp_path / "bigger.toml"
    scenario_path.write_text(_to_toml(json.loads(json.dumps(BIGGER))))
    bigger = small(**{k: BIGGER[k] for k in ("name", "sweep")})
    reference = tmp_path / "local"
    generate(bigger, reference, workers=1, progress=False, records_per_shard=1)
    url = f"s3://{BUCKET}/dask-killed"
    args = ["generate", str(scenario_path), "-o", url, "--records-per-shard", "1"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "cmsim", *args, "--scheduler", cluster.scheduler_address],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        deadline = time.time() + 300
        while time.time() < deadline and not any(k.startswith(".work/shard-") for k in keys(s3, "dask-killed")):
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=60)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
    after_kill = keys(s3, "dask-killed")
    journal = [k for k in after_kill if k.startswith(".work/shard-")]
    assert 1 <= len(journal) < 20 and "manifest.json" not in after_kill  # killed mid-run
    seen = []
    result = generate(
        bigger,
        url,
        scheduler=cluster.scheduler_address,
        progress=False,
        records_per_shard=1,
        on_shard=lambda e: seen.append(e["shard"]),
    )
    assert result.records == 20 and result.skipped_shards >= 1 and len(seen) == len(set(seen))
    assert result.skipped_shards + len(seen) == 20
    assert verify_dataset(url) == []
    assert s3_tree(s3, "dask-killed") == tree_bytes(reference)


@pytest.mark.slow
def test_a_worker_lost_mid_shard_is_retried_without_a_duplicate(s3, apart, tmp_path):
    import threading

    cluster, client = apart
    bigger = small(**{k: BIGGER[k] for k in ("name", "sweep")})
    reference = tmp_path / "local"
    generate(bigger, reference, workers=1, progress=False, records_per_shard=5)
    url = f"s3://{BUCKET}/dask-lost"
    seen, outcome = [], {}

    def drive():
        try:
            outcome["result"] = generate(
                bigger,
                url,
                scheduler=cluster.scheduler_address,
                progress=False,
                records_per_shard=5,
                on_shard=lambda e: seen.append(e["shard"]),
            )
        except BaseException as exc:  # noqa: BLE001 - reported below
            outcome["error"] = exc

    driver = threading.Thread(target=drive)
    driver.start()
    killed = None
    deadline = time.time() + 300
    while killed is None and time.time() < deadline and driver.is_alive():
        for worker, tasks in client.processing().items():
            if any(str(t).startswith("run_shard") for t in tasks):
                killed = client.run(os.getpid, workers=[worker])[worker]
                os.kill(killed, signal.SIGKILL)
                break
        time.sleep(0.01)
    driver.join(timeout=600)
    assert killed is not None and "error" not in outcome, outcome
    assert sorted(seen) == [0, 1, 2, 3]  # each shard once
    assert [k for k in keys(s3, "dask-lost") if k.startswith(".work/shard-")] == [
        f".work/shard-{k:05d}.json" for k in range(4)
    ]
    assert outcome["result"].records == 20
    assert s3_tree(s3, "dask-lost") == tree_bytes(reference)
