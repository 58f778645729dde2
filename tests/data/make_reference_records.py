"""Write the golden records of tests/test_golden_records.py: short runs of the paper's model, every channel.

Run from the repository root (``python tests/data/make_reference_records.py``) with the code whose
records are to be the reference; it overwrites ``tests/data/golden_records.npz``. The channels are
kept in float64 (the kernel's own numbers), so that a later change of the code can be checked to
1e-9 of each channel's RMS.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.profiles import Ramp, Step
from cmsim.dynamics.simulate import prepare, simulate_prepared
from cmsim.faults.bearing import RaceDefect
from cmsim.faults.gear import RootCrack
from cmsim.transmission import paper_transmission

FILE = Path(__file__).with_name("golden_records.npz")

_BASE = {"torque_nm": 100.0, "speed_rpm": 1000.0, "duration_s": 0.004, "settle_s": 0.002, "positions": 64}
_DEFECT = RaceDefect("1b1", "outer", 1.0e-3, 20e-6)  # in the load zone

#: the golden configurations: name -> RunOptions keywords over _BASE
CONFIGURATIONS = {
    "precalculated": {},
    "precalculated_friction_audit": {"friction": 0.05, "cage_slip": 0.01, "energy_audit": True},
    "precalculated_bearing_fault": {"bearing_faults": (_DEFECT,), "friction": 0.03},
    "precalculated_gear_fault": {"gear_faults": (RootCrack(1, 5, 2.0e-3),)},
    "precalculated_torque_step_audit": {
        "torque_profile": Step(60.0, 100.0, 0.003),
        "friction": 0.03,
        "energy_audit": True,
        "profile_tables": 3,
    },
    "precalculated_speed_ramp": {"speed_profile": Ramp(800.0, 1000.0, 0.0, 0.006), "friction": 0.03},
    "precalculated_dop853": {"method": "dop853", "rtol": 1e-7, "duration_s": 0.001, "settle_s": 0.0005},
    "original": {"mesh_model": "original"},
    "original_friction_fault_audit": {
        "mesh_model": "original",
        "friction": 0.05,
        "bearing_faults": (_DEFECT,),
        "cage_slip": 0.01,
        "energy_audit": True,
    },
    "original_speed_ramp_torque_ramp": {
        "mesh_model": "original",
        "speed_profile": Ramp(800.0, 1000.0, 0.0, 0.006),
        "torque_profile": Ramp(80.0, 100.0, 0.0, 0.006),
    },
}


def options_of(name: str) -> RunOptions:
    """The RunOptions of a golden configuration."""
    return RunOptions(**{**_BASE, **CONFIGURATIONS[name]})


def record_of(name: str) -> dict[str, np.ndarray]:
    """Every channel of the configuration's run, float64."""
    transmission = paper_transmission()
    options = options_of(name)
    prepared = prepare(transmission, options)
    record = simulate_prepared(transmission, options, prepared, channel_dtype=np.float64)
    return dict(record.channels)


def main() -> int:
    arrays = {}
    for name in CONFIGURATIONS:
        for channel, values in record_of(name).items():
            arrays[f"{name}/{channel}"] = values
        print(name, flush=True)
    np.savez_compressed(FILE, **arrays)
    print(f"{FILE}: {FILE.stat().st_size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
