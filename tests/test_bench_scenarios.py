"""The scenarios `cmsim bench` generates pass the limits checked at load (the benchmark runs to its end)."""

import pytest

from cmsim.bench import MEMORY_RECORD_S, bench_scenario


@pytest.mark.parametrize(
    ("torques", "repeats", "duration_s"), [(8, 6, 0.5), (50, 2, MEMORY_RECORD_S), (500, 2, MEMORY_RECORD_S)]
)
def test_the_benchmark_scenarios_are_valid(torques, repeats, duration_s):
    scenario = bench_scenario(torques, repeats, duration_s, "bench")
    assert len(scenario.axis("torque_nm").values) == torques
