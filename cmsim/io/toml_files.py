"""Reading a TOML file into a mapping, every failure as one :class:`~cmsim.errors.InputError`.

The error names the file as the user gave it (not an absolute path): a missing
file, a directory, an unreadable file, text that is not UTF-8, invalid TOML
(with line and column), or nesting deeper than :data:`MAX_DEPTH` levels,
each in one line.
"""

from __future__ import annotations

import os
import tomllib
from typing import Any

from cmsim.errors import InputError
from cmsim.validation import describe

__all__ = ["MAX_DEPTH", "nesting_depth", "read_toml"]

#: deepest nesting of tables and arrays a file may have (a compound fault with a severity list needs 6)
MAX_DEPTH = 16


def _read_text(file: Any) -> tuple[str, str]:
    """The name (as given) and the text of a TOML file or binary/text stream."""
    if hasattr(file, "read"):
        name = str(getattr(file, "name", "<stream>"))
        try:
            content = file.read()
        except OSError as err:
            raise InputError(name, f"cannot read: {err.strerror or err}") from None
    else:
        try:
            name = os.fsdecode(os.fspath(file))
        except TypeError:
            raise InputError("file", f"{describe(file)}, expected a path") from None
        try:
            with open(name, "rb") as stream:
                content = stream.read()
        except FileNotFoundError:
            raise InputError(name, "no such file") from None
        except IsADirectoryError:
            raise InputError(name, "is a directory, expected a TOML file") from None
        except PermissionError:
            raise InputError(name, "permission denied") from None
        except OSError as err:
            raise InputError(name, f"cannot read: {err.strerror or err}") from None
    if isinstance(content, bytes):
        try:
            content = content.decode("utf-8-sig")
        except UnicodeDecodeError as err:
            raise InputError(name, f"not UTF-8 text ({err.reason} at byte {err.start})") from None
    return name, content


def read_toml(file: Any) -> tuple[dict[str, Any], str]:
    """The content of a TOML file and the name to show for it.

    Parameters
    ----------
    file : str, bytes, os.PathLike or file object
        A path, or an open binary or text stream (its ``name`` attribute, if
        any, is used in messages; ``"<stream>"`` otherwise). A UTF-8 byte
        order mark is skipped.

    Returns
    -------
    data : dict
        The parsed TOML document.
    name : str
        The file name as given (``os.fsdecode`` of the path), for messages
        about the content.

    Raises
    ------
    InputError
        At the file name, for a missing file, a directory, an unreadable file,
        text that is not UTF-8, invalid TOML (with line and column, in one
        line) or too deep a nesting; at ``file`` if ``file`` is neither a path
        nor a stream.
    """
    name, text = _read_text(file)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(name, f"invalid TOML: {' '.join(str(err).split())}") from None
    except RecursionError:
        raise InputError(
            name, f"nested too deeply to parse; allowed: at most {MAX_DEPTH} levels of tables and arrays"
        ) from None
    depth = nesting_depth(data)
    if depth > MAX_DEPTH:
        raise InputError(name, f"nested {depth} levels deep; allowed: at most {MAX_DEPTH} levels of tables and arrays")
    return data, name


def nesting_depth(value: Any) -> int:
    """Levels of tables and arrays in a parsed TOML value (a scalar: 0), without recursion."""
    deepest = 0
    stack = [(value, 0)]
    while stack:
        item, level = stack.pop()
        children = item.values() if isinstance(item, dict) else item if isinstance(item, list) else None
        if children is None:
            continue
        deepest = max(deepest, level + 1)
        stack.extend((child, level + 1) for child in children)
    return deepest
