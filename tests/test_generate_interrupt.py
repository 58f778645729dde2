"""Ctrl-C during `cmsim generate`: it says which shards it waits for, waits for them, and leaves no process."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = [
    pytest.mark.slow,  # a dataset generated in a fresh process
    pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc"),
]

SCENARIO = """
name = "interrupt"
seed = 3

[record]
duration_s = 0.6
settle_s = 0.0
channels = ["housing_accel", "tacho"]

[sweep]
torque_nm = [40.0, 60.0, 80.0, 100.0]
speed_rpm = [1000.0]
cage_slip = [0.01]
repeats = 8
"""


def _children(pid: int) -> list[int]:
    return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split()[2]
    except FileNotFoundError:
        return False
    return state != "Z"


def test_sigint_waits_for_the_running_shards_says_so_and_leaves_no_process(tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text(SCENARIO)
    out = tmp_path / "ds"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "cmsim", "generate", str(scenario), "-o", str(out), "--workers", "2"]
        + ["--records-per-shard", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        # Ctrl-C's default action, even where this test runs in a background job (which ignores SIGINT)
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 300
        while not list(out.glob("records/part-*")):  # one shard written: the pool runs
            assert proc.poll() is None, proc.communicate()[1]
            assert time.monotonic() < deadline
            time.sleep(0.05)
        workers = _children(proc.pid)
        assert len(workers) == 2
        proc.send_signal(signal.SIGINT)  # to the driver only; on a terminal the workers get it too (and ignore it)
        t0 = time.monotonic()
        _, err = proc.communicate(timeout=120)
        waited = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    assert "interrupted: waiting for the" in err and "running shard" in err
    assert "shard " in err and "(cases " in err  # which shards, by their cases
    assert "left" in err or "running for" in err  # how long
    assert "the same command resumes" in err
    assert waited < 60  # shards of two 0.6 s records, not the rest of the dataset
    assert not any(_alive(pid) for pid in workers)
    # the shards that were running were finished and written, not dropped: at least two shards exist
    assert len(list(out.glob("records/part-*"))) >= 2
    assert not (out / "manifest.json").exists()  # the dataset is not finalised: a resume completes it
