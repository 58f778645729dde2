"""``cmsim verify``: every problem of a dataset directory, one line each, never an exception."""

from __future__ import annotations

from ..errors import InputError
from .integrity import inspect_dataset

__all__ = ["verify_dataset"]


def verify_dataset(path, storage_options: dict | None = None) -> list[str]:
    """Every problem of the dataset directory ``path`` (:func:`cmsim.engine.integrity.inspect_dataset`
    with every record decoded; a URL read with ``storage_options``); an empty list when the dataset is what
    its manifest promises."""
    try:
        return inspect_dataset(path, decode_records=True, storage_options=storage_options).problems
    except InputError as exc:
        return [str(exc)]
    except Exception as exc:  # noqa: BLE001 - verify reports, it never raises: an unforeseen failure is one more line
        return [f"could not be checked: {type(exc).__name__}: {' '.join(str(exc).split())[:160]}"]
