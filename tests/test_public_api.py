"""The public API: every name of ``cmsim.__all__`` resolves, and the entry points carry numpydoc
docstrings whose examples run (numpydoc's section names, the doctest module of the standard library)."""

from __future__ import annotations

import doctest
import inspect

import pytest

import cmsim

ENTRY_POINTS = (
    "simulate",
    "modal_analysis",
    "generate",
    "load_scenario",
    "load_dataset",
    "mesh_table",
    "threshold_study",
)
SECTIONS = ("Parameters\n----------", "Returns\n-------", "References\n----------", "Examples\n--------")


def test_every_public_name_resolves():
    assert sorted(set(cmsim.__all__)) == sorted(cmsim.__all__)
    for name in cmsim.__all__:
        assert getattr(cmsim, name) is not None, name
    with pytest.raises(AttributeError):
        cmsim.no_such_name  # noqa: B018 - the attribute access is the test


def _documented_parameters(doc: str) -> dict[str, bool]:
    """The names of a numpydoc Parameters section ("a, b : type" lines), each -> whether a type is given."""
    lines = doc.split("Parameters\n----------\n", 1)[1].splitlines()
    names: dict[str, bool] = {}
    for line, following in zip(lines, [*lines[1:], ""], strict=True):
        if following.startswith("---"):  # the next section's title
            break
        if line and not line.startswith(" "):
            head, _, kind = line.partition(" : ")
            for n in head.split(","):
                names[n.strip().lstrip("*")] = bool(kind.strip())
    return names


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_entry_point_has_numpydoc_sections_and_typed_parameters(name):
    function = getattr(cmsim, name)
    doc = inspect.getdoc(function)
    assert doc
    for section in SECTIONS:
        assert section in doc, f"{name}: no {section.splitlines()[0]} section"
    documented = _documented_parameters(doc)
    for p in inspect.signature(function).parameters.values():
        assert p.name in documented, f"{name}: parameter {p.name} is not in the Parameters section"
        # a physics function may not import the transmission model above it (tests/test_layers.py):
        # there the type is the docstring's "name : Type"
        typed = p.annotation is not inspect.Parameter.empty or documented[p.name]
        assert typed, f"{name}: parameter {p.name} has neither a type hint nor a documented type"
    signature = inspect.signature(function)
    assert signature.return_annotation is not inspect.Signature.empty, f"{name}: no return type"


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_entry_point_examples_run(name):
    function = getattr(cmsim, name)
    finder = doctest.DocTestFinder(recurse=False)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(function, name, globs={"cmsim": cmsim})
    assert tests and tests[0].examples, f"{name}: no example"
    for test in tests:
        runner.run(test)
    assert runner.failures == 0, f"{name}: {runner.failures} example(s) failed"
