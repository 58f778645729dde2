"""Axis labels with units for the columns of a cases or features table, and short texts of value lists."""

from __future__ import annotations

import re

__all__ = ["column_label", "feature_label", "feature_unit", "format_values", "short_value"]

#: column -> (quantity, unit) of the operating-point and label columns a plot puts on an axis
_COLUMNS = {
    "torque_nm": ("torque", "N m"),
    "speed_rpm": ("speed", "rpm"),
    "friction": ("friction coefficient", "1"),
    "cage_slip": ("cage slip", "1"),
    "fault_severity": ("fault severity", "1"),
    "gmf_hz": ("GMF", "Hz"),
}
#: text columns -> their name in titles
_TEXT_COLUMNS = {"fault_class": "fault class", "fault_type": "fault type", "fault_location": "fault location"}
#: short forms of a value in a legend: column -> (prefix, unit)
_SHORT = {"torque_nm": ("", "N m"), "speed_rpm": ("", "rpm"), "friction": ("friction ", ""), "cage_slip": ("slip ", "")}
#: the unit a column name ends with -> the unit shown
_SUFFIX_UNITS = (
    ("_nm", "N m"),
    ("_rpm", "rpm"),
    ("_m_s2", "m/s^2"),
    ("_hz", "Hz"),
    ("_mm", "mm"),
    ("_um", "um"),
    ("_n", "N"),
    ("_m", "m"),
    ("_s", "s"),
    ("_w", "W"),
)
#: metrics without a unit (ratios of amplitudes of one signal)
_DIMENSIONLESS = re.compile(
    r"^(CrestFactor|Kurtosis|Skewness|ShapeFactor|ImpulseFactor|ClearanceFactor|FM4|NA4|M6A|M8A)"
)


def column_label(column: str) -> str:
    """``"torque [N m]"`` for ``torque_nm``: the quantity and the unit of a column named after its unit."""
    if column in _COLUMNS:
        name, unit = _COLUMNS[column]
        return f"{name} [{unit}]"
    for suffix, unit in _SUFFIX_UNITS:
        if column.endswith(suffix) and len(column) > len(suffix):
            return f"{column[: -len(suffix)].replace('_', ' ')} [{unit}]"
    return column


def feature_unit(feature: str, units: dict[str, str] | None = None, definitions: dict[str, str] | None = None) -> str:
    """The unit of a feature ``<channel>__<Metric>``: the one its definition ends with (``[m/s^2]``), else
    ``1`` for a ratio metric (kurtosis, crest factor, FM4, ...), else the channel's unit, else the unit its
    channel's name ends with; ``""`` when none is known."""
    text = (definitions or {}).get(feature, "")
    found = re.search(r"\[([^\[\]]+)\]\s*$", text)
    if found:
        return found.group(1)
    channel, _, metric = feature.partition("__")
    if not metric:
        return ""
    if _DIMENSIONLESS.match(metric):
        return "1"
    if units and channel in units:
        return units[channel]
    label = column_label(channel)
    return label[label.rindex("[") + 1 : -1] if label.endswith("]") else ""


def feature_label(feature: str, units: dict[str, str] | None = None, definitions: dict[str, str] | None = None) -> str:
    """``"accel_1b1_m_s2__RMS [m/s^2]"``: the feature's name and its unit."""
    unit = feature_unit(feature, units, definitions)
    return f"{feature} [{unit}]" if unit else feature


#: the most distinct values a title lists one by one; more are given as their count and range
MAX_LISTED = 6


def format_values(column: str, values) -> str:
    """``"torque 20, 60 N m"``: the distinct values of a column, sorted, with its unit (more than
    :data:`MAX_LISTED` numbers: ``"fault severity 14 values, 4e-05 to 0.00024 m"``)."""
    distinct = sorted({v for v in values}, key=_sort_key)
    if len(distinct) > MAX_LISTED and all(isinstance(v, float | int) for v in distinct):
        shown = f"{len(distinct)} values, {distinct[0]:g} to {distinct[-1]:g}"
    else:
        shown = ", ".join(f"{v:g}" if isinstance(v, float | int) else str(v) for v in distinct)
    if column in _COLUMNS:
        name, unit = _COLUMNS[column]
        return f"{name} {shown}" + ("" if unit == "1" else f" {unit}")
    return f"{_TEXT_COLUMNS.get(column, column)} {shown}"


def short_value(column: str, value) -> str:
    """``"20 N m"``, ``"friction 0.03"``: one value of a column as a legend shows it."""
    text = f"{value:g}" if isinstance(value, float | int) else str(value)
    prefix, unit = _SHORT.get(column, (f"{_TEXT_COLUMNS.get(column, column)} ", ""))
    return f"{prefix}{text}" + (f" {unit}" if unit else "")


def _sort_key(v):
    """Numbers before text, each in its natural order."""
    if isinstance(v, int | float):
        return (0, float(v), "")
    return (1, 0.0, str(v))
