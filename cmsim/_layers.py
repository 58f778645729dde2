"""The layer order of cmsim's modules, lowest first; tests/test_layers.py enforces it.

A module may import modules of its own unit and of units in lower layers, never of a higher
layer; units in one layer do not import each other. A unit is a sub-package (``cmsim.contact``)
or a top-level module (``cmsim.errors``); the package itself (``cmsim``, which only holds the
version and the lazily resolved public names) is the lowest unit.
"""

from __future__ import annotations

LAYERS: tuple[tuple[str, ...], ...] = (
    # foundation
    ("cmsim", "_layers"),
    ("errors",),
    ("units",),
    ("validation",),
    ("nodes",),
    # physics, in the order data flows through it; the transmission model sits on top
    ("geometry",),
    ("tolerances",),
    ("fe",),
    ("faults",),
    ("contact",),
    ("stiffness",),
    ("dynamics",),
    ("signals",),
    ("features",),
    ("transmission_checks",),
    ("transmission",),
    ("drivetrain",),
    ("transmission_config",),
    # a fleet of machines drawn within their tolerances
    ("population",),
    # the disk
    ("io",),
    # scenarios, cases and the runner
    ("engine",),
    # what is built on datasets
    ("plots",),
    ("thresholds", "studies", "ml", "report"),
    ("bench",),
    # the command line
    ("cli",),
    ("__main__",),
)

PHYSICS: tuple[str, ...] = (
    "geometry",
    "tolerances",
    "fe",
    "faults",
    "contact",
    "stiffness",
    "dynamics",
    "signals",
    "features",
    "transmission_checks",
    "transmission",
    "drivetrain",
    "transmission_config",
)
