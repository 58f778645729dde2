"""The error types cmsim raises: bad input, a failing environment, a damaged dataset.

Every user mistake (a wrong key, a value out of range, an unreadable file, a
diverging integration) becomes an :class:`InputError` whose message is one line
naming what is wrong and what is allowed; the CLI turns it into exit code 2.
A problem of the machine rather than of the input (a full disk, a permission
refused, a worker process killed) is an :class:`EnvironmentFailure`, and a
dataset whose files do not match its manifest is a :class:`DamagedDataset`;
the CLI turns both into exit code 1. All three survive pickling, so they
cross from a worker process to the driver unchanged.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["DamagedDataset", "EnvironmentFailure", "InputError", "did_you_mean"]


class _FieldMessage(Exception):
    """An error of one line, ``"<field>: <message>"``, rebuilt from its two parts when unpickled."""

    def __init__(self, field: str, message: str):
        self.field = field
        self.reason = message
        super().__init__(f"{field}: {message}" if field else message)

    def __reduce__(self):
        return (type(self), (self.field, self.reason))


class InputError(_FieldMessage, ValueError):
    """Bad input, with a one-line message naming the field and what is allowed.

    Parameters
    ----------
    field : str
        Dotted path of the offending field (``"gear1.teeth"``,
        ``"sweep.torque_nm[2]"``); may be empty for errors not tied to a field.
    message : str
        What is wrong and what is allowed, without the field name.
    """

    def at(self, prefix: str) -> InputError:
        """The same error with ``prefix`` put in front of its field path."""
        if not prefix:
            return self
        field = f"{prefix}.{self.field}" if self.field else prefix
        if self.field.startswith("["):
            field = f"{prefix}{self.field}"
        return InputError(field, self.reason)


class EnvironmentFailure(_FieldMessage, RuntimeError):
    """The machine, not the input, stopped the work: a full disk, a permission refused, a killed worker.

    Parameters
    ----------
    field : str
        What was being done or written (``"-o"``, ``"records/part-00003.parquet"``,
        ``"case 1f2e...-0000"``); may be empty.
    message : str
        What happened, in one line.
    """


class DamagedDataset(RuntimeError):
    """A dataset whose files do not match what its manifest promises.

    Parameters
    ----------
    path : str
        The dataset directory as the user gave it.
    problem : str
        The first problem found, in one line (``cmsim verify`` lists them all).
    """

    def __init__(self, path: str, problem: str):
        self.path = path
        self.problem = problem
        super().__init__(f"dataset '{path}' is damaged: {problem}; run 'cmsim verify {path}' for every problem")

    def __reduce__(self):
        return (type(self), (self.path, self.problem))


def did_you_mean(name: str, allowed: Iterable[str]) -> str:
    """A ``" (did you mean 'x'?)"`` hint for a misspelt key, or ``""``."""
    close = difflib.get_close_matches(name, list(allowed), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""
