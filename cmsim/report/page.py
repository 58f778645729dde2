"""The report page: assembled from the tables and figures, written atomically outside the dataset."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ..errors import InputError
from ..io.atomic import atomic_write_bytes
from .figures import report_channel, report_figures
from .tables import (
    class_split_counts,
    esc,
    file_rows,
    html_table,
    operating_point_counts,
    summary_rows,
)

__all__ = ["build_report", "check_report_path", "write_report"]

#: the page may load nothing from elsewhere and run no script: images only from its own data: URIs
_POLICY = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #ccc; }
p.lead { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.hash, #files td:last-child { font-family: monospace; font-size: 0.85em; word-break: break-all; }
figure { margin: 1em 0 2em; } figure img { display: block; max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.9em; margin-top: 0.3em; }
p.missing { color: #a40; }
pre { background: #f7f7f7; padding: 0.8em; overflow-x: auto; font-size: 0.8em; }
"""


def check_report_path(path, dataset=None, field: str = "path") -> Path:
    """``path`` checked as the report's file: an .html file in a folder that exists, not a folder, and (when
    ``dataset`` is given) outside the dataset directory (it would be a foreign file there). Raises InputError
    naming ``field``."""
    out = Path(path)
    if out.suffix.lower() not in (".html", ".htm"):
        raise InputError(field, f"'{path}' must be an .html file")
    if out.parent != Path("") and not out.parent.is_dir():
        raise InputError(field, f"folder '{out.parent}' does not exist")
    if out.is_dir():
        raise InputError(field, f"'{path}' is a folder; allowed: an .html file")
    if dataset is not None:
        target, root = Path(os.path.realpath(out)), Path(os.path.realpath(dataset))
        if target == root or root in target.parents:
            raise InputError(field, f"'{path}' is inside the dataset directory '{dataset}'; allowed: a path outside it")
    return out


def _section(section_id: str, title: str, body: str) -> str:
    return f'<section id="{section_id}"><h2>{esc(title)}</h2>{body}</section>'


def _figure_html(index: int, fig) -> str:
    if fig.png is None:
        body = f'<p class="missing">Not drawn: {esc(fig.missing)}</p>'
    else:
        body = (
            f'<figure id="figure-{index}"><img src="{fig.data_uri()}" alt="{esc(fig.title)}">'
            f"<figcaption>{esc(fig.caption)}</figcaption></figure>"
        )
    return f"<h3>{esc(fig.title)}</h3>{body}"


def build_report(ds, channel: str | None = None) -> str:
    """The HTML text of the report of dataset ``ds`` (a Dataset or its directory, opened checked).

    ``channel`` is the channel the figures draw (default: the first housing acceleration with features).
    """
    from ..engine.reader import load_dataset

    ds = load_dataset(ds)
    if channel is not None and channel not in ds.channels:
        from ..errors import did_you_mean

        raise InputError(
            "--channel",
            f"'{channel}' is not in the dataset{did_you_mean(channel, ds.channels)}; allowed: {', '.join(ds.channels)}",
        )
    channel = channel or report_channel(ds)
    cases = ds.checked_cases
    name = ds.manifest["name"]
    description = ds.manifest["scenario"].get("description", "")

    summary = (
        '<table id="summary"><tbody>'
        + "".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in summary_rows(ds))
        + "</tbody></table>"
    )
    scenario_json = json.dumps(ds.manifest["scenario"], indent=2, sort_keys=True)
    scenario = (
        summary
        + "<details><summary>Resolved scenario (JSON, as stored in manifest.json)</summary>"
        + f'<pre id="scenario-json">{esc(scenario_json)}</pre></details>'
    )
    header, rows = class_split_counts(cases)
    counts = "<h3>Records per class and split</h3>" + html_table(header, rows, "counts-class-split")
    header, rows, labels = operating_point_counts(cases)
    counts += "<h3>Records per operating point and class</h3>" + html_table(
        header, rows, "counts-operating-point", numeric_from=labels
    )
    figures = "".join(_figure_html(i, f) for i, f in enumerate(report_figures(ds, channel)))
    manifest_bytes = (ds.path / "manifest.json").read_bytes()
    files = (
        "<p>SHA-256 and rows as listed in manifest.json, each checked against its file when the report was "
        f"made; manifest.json itself: {len(manifest_bytes)} bytes, SHA-256 "
        f'<span class="hash" id="manifest-sha256">{hashlib.sha256(manifest_bytes).hexdigest()}</span>.</p>'
        + html_table(["file", "rows", "size [bytes]", "SHA-256"], file_rows(ds), "files")
    )
    body = "".join(
        [
            f"<h1>Dataset report: {esc(name)}</h1>",
            f'<p class="lead">{esc(description)}</p>' if description else "",
            _section("scenario", "Scenario", scenario),
            _section("counts", "Records", counts),
            _section("figures", f"Figures of {channel}", figures),
            _section("file-list", "Files", files),
        ]
    )
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f'<meta http-equiv="Content-Security-Policy" content="{_POLICY}">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>cmsim dataset report: {esc(name)}</title><style>{_STYLE}</style></head>"
        f"<body>{body}</body></html>\n"
    )


def write_report(dataset, path, channel: str | None = None, field: str = "path") -> Path:
    """Write the report of ``dataset`` (its directory) to the HTML file ``path`` atomically; returns the path.

    The file's name and folder are checked first, then the dataset is opened checked
    (:func:`cmsim.engine.reader.load_dataset`: InputError for no dataset, DamagedDataset for a damaged one),
    then that ``path`` lies outside it (:func:`check_report_path`, errors naming ``field``).
    """
    from ..engine.reader import load_dataset

    check_report_path(path, None, field)
    ds = load_dataset(dataset)
    out = check_report_path(path, ds.path, field)
    text = build_report(ds, channel)
    atomic_write_bytes(out, text.encode("utf-8"))
    return out
