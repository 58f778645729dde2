"""Shared fixtures: the seed paper's transmission and its generated geometry."""

import pytest

from cmsim.geometry import pair_geometry
from cmsim.transmission import paper_transmission


@pytest.fixture(scope="session")
def paper():
    return paper_transmission()


@pytest.fixture(scope="session")
def paper_pair(paper):
    return pair_geometry(paper)


@pytest.fixture
def diverging_at_80(monkeypatch):
    """Stage a failing case: every value the integration cannot survive is refused at load, so the
    80 N m cases are made to raise what a diverging integration raises (in-process runs only)."""
    from cmsim.engine import case_run
    from cmsim.errors import InputError

    real = case_run.simulate

    def simulate(transmission, options, **kw):
        if options.torque_nm == 80.0:
            raise InputError("integration", f"case {kw.get('case')}: the solution diverged at t = 0.001 s")
        return real(transmission, options, **kw)

    monkeypatch.setattr(case_run, "simulate", simulate)


def pytest_configure(config):
    """Keep the mesh-table cache of the test run in a folder of its own."""
    import os
    import tempfile

    os.environ["CMSIM_CACHE_DIR"] = tempfile.mkdtemp(prefix="cmsim-test-cache-")
