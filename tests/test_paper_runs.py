"""One run of the paper study: prepared once, and its record the one a plain simulate gives."""

import numpy as np

from cmsim.dynamics import simulate as simulate_module
from cmsim.dynamics.dofs import N_DOF, dof
from cmsim.io.mesh_tables import mesh_table
from cmsim.studies import paper as paper_module
from cmsim.studies.paper import PaperOptions, RunSpec, run_one

#: a short run: 0.03 s after 0.01 s of settling at 1000 rpm (14 mesh periods of the 28-tooth pinion)
SPEC = RunSpec(torque_nm=50.0, speed_rpm=1000.0, duration_s=0.03)
OPTIONS = PaperOptions(torques_nm=(50.0,), duration_s=0.06, settle_s=0.01)


def test_a_run_is_prepared_once_and_integrates_what_simulate_integrates(paper, monkeypatch):
    calls = []
    real = simulate_module.prepare

    def counting(*args, **kwargs):
        calls.append(args[1])
        return real(*args, **kwargs)

    monkeypatch.setattr(simulate_module, "prepare", counting)
    summary = run_one(paper, SPEC, OPTIONS)
    assert len(calls) == 1  # the packed arrays and the static equilibrium of a run are computed once
    monkeypatch.setattr(simulate_module, "prepare", real)

    run = paper_module._run_options(SPEC, OPTIONS)
    table, _ = mesh_table(paper, simulate_module.gear1_torque_nm(paper, run), positions=run.positions)
    record = simulate_module.simulate(paper, run, table=table)
    np.testing.assert_array_equal(summary.dte_m, record["dte_m"][: len(summary.dte_m)].astype(float))
    # the equilibrium in the summary is the state the integration started from, not one it changed
    q0 = real(paper, run, table)[1][:N_DOF]
    assert summary.static_xy_m["1b1"] == (float(q0[dof("1b1", "x")]), float(q0[dof("1b1", "y")]))
