"""Figures of a dataset that say what they show: :func:`dataset_figure` (a matplotlib Figure) and
:func:`plot_dataset` (the same, written to a PNG).

Kinds: ``spectrum`` (mean amplitude spectrum per group, in the channel's unit), ``harmonics`` (the first five
GMF harmonics per group, seed figure 8), ``waterfall`` (one row per group in dB below the peak), ``orbit``
(a node's orbit per torque with the bearing's clearance circle), ``resonance`` (the resonance curve of a speed
sweep), ``envelope`` (envelope spectrum per fault class, bearing defect lines marked) and ``features`` (a
feature against load per fault class). ``where`` selects records with a pandas query on the cases table
joined with the features (``"friction == 0.03"``); ``group`` chooses the lines (``class``,
``operating_point`` or a column); titles and legends state the grouping, the records used and what each
line averages over.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ._common import save_figure

__all__ = ["KINDS", "dataset_figure", "default_channel", "plot_dataset"]

#: the figure kinds of :func:`dataset_figure`
KINDS = ("spectrum", "harmonics", "waterfall", "orbit", "resonance", "envelope", "features")
#: the grouping each kind uses when ``group`` is not given ("auto": by class when there are several)
_DEFAULT_GROUP = {
    "spectrum": "auto",
    "harmonics": "operating_point",
    "waterfall": "operating_point",
    "envelope": "class",
    "features": "class",
    "orbit": "torque_nm",
}


def default_channel(channels, kind: str = "spectrum") -> str | None:
    """The channel a kind draws by default: a bearing's force along the line of action, else a housing
    acceleration (the envelope and features kinds: a housing acceleration first); None when neither is kept."""
    order = ("_m_s2", "_force_loa_n") if kind in ("envelope", "features") else ("_force_loa_n", "_m_s2")
    for suffix in order:
        found = [c for c in channels if c.endswith(suffix) and c.startswith(("bearing_", "accel_"))]
        if found:
            return found[0]
    return None


def _signal_channels(channels) -> list[str]:
    return [c for c in channels if c.startswith(("bearing_", "accel_")) or c in ("dte_m", "te_angular_m")] or list(
        channels
    )


def check_channel(ds, kind: str, channel: str | None) -> str:
    """The channel of a spectral kind: ``channel`` or the default, refused (listing the channels the dataset
    has) when the dataset lacks it."""
    name = channel if channel is not None else default_channel(ds.channels, kind)
    if name is None or name not in ds.channels:
        from ..errors import did_you_mean

        shown = ", ".join(_signal_channels(ds.channels))
        if channel is None:
            raise InputError(
                "--channel",
                f"the dataset keeps no bearing force along the line of action nor housing acceleration to draw by "
                f"default; give --channel, one of: {shown}",
            )
        hint = did_you_mean(name, ds.channels)
        raise InputError("--channel", f"'{name}' is not in the dataset{hint}; allowed: {shown}")
    return name


def _envelope_band(ds) -> tuple[float, float]:
    """The envelope band of the dataset's features ([features].envelope_band_hz), else the default."""
    from ..features.extract import FeatureOptions

    scenario = ds.manifest.get("scenario", {}) if isinstance(ds.manifest, dict) else {}
    band = (scenario.get("features") or {}).get("envelope_band_hz")
    low, high = band if band else FeatureOptions().envelope_band_hz
    return float(low), min(float(high), ds.sample_rate_hz / 2)


def dataset_figure(ds, kind: str, *, channel=None, x: str = "orders", where=None, group=None, feature=None):
    """The figure ``kind`` of dataset ``ds`` (a :class:`cmsim.engine.reader.Dataset` or its directory).

    Parameters
    ----------
    ds : Dataset or path
        The dataset.
    kind : str
        One of :data:`KINDS`.
    channel : str, optional
        The channel of the spectral kinds and of ``features`` (default :func:`default_channel`); the node of
        ``orbit`` (``1b1``; default the first node with an orbit).
    x : str
        ``"orders"`` (of each record's GMF; envelope: of its bearing's shaft) or ``"hz"``: the frequency axis
        of spectrum, waterfall and envelope.
    where : str, optional
        A pandas query on the cases joined with the features; only the records it keeps are drawn.
    group : str, optional
        ``"class"``, ``"operating_point"`` or a column; default per kind (spectrum: by class when the
        selection has several classes, else by operating point; harmonics, waterfall: operating point;
        envelope, features: class; orbit: torque).
    feature : str, optional
        The feature of ``features``: ``<channel>__<Metric>`` or a metric of ``channel`` (default RMS).

    Returns
    -------
    matplotlib.figure.Figure
        Drawn headless (Agg); the caller saves or closes it.
    """
    from ..engine.reader import load_dataset

    ds = load_dataset(ds)
    if kind not in KINDS:
        raise InputError("--kind", f"'{kind}' is not allowed; allowed: {', '.join(KINDS)}")
    if kind == "resonance":
        from .resonance import resonance_figure

        return resonance_figure(ds)
    from .dataset_select import select

    shown = ("torque_nm",) if kind in ("features", "orbit") else ()
    sel = select(ds, where=where, group=group, default_group=_DEFAULT_GROUP[kind], shown=shown)
    if kind == "orbit":
        from .dataset_orbits import orbit_figure, orbit_node
        from .resonance import dataset_transmission

        node = orbit_node(ds.channels, channel)
        try:
            machine = dataset_transmission(ds)
        except Exception:  # noqa: BLE001 - a scenario this version cannot rebuild: the orbit without its circle
            machine = None
        return orbit_figure(ds, sel, node, machine)
    if kind == "features":
        from .dataset_features import feature_figure, feature_name

        base = channel if channel is not None else default_channel(ds.channels, kind)
        return feature_figure(ds, sel, feature_name(ds, feature, base))
    from . import dataset_spectra as spectra

    name = check_channel(ds, kind, channel)
    if kind == "spectrum":
        return spectra.spectrum_figure(ds, sel, name, x=x)
    if kind == "waterfall":
        return spectra.waterfall_figure(ds, sel, name, x=x)
    if kind == "harmonics":
        return spectra.harmonics_figure(ds, sel, name)
    return spectra.envelope_figure(ds, sel, name, x=x, band_hz=_envelope_band(ds))


def plot_dataset(ds, kind: str, path: Path, channel=None, **options) -> Path:
    """Draw :func:`dataset_figure` ``(ds, kind, channel=channel, **options)`` to the PNG ``path``."""
    return save_figure(dataset_figure(ds, kind, channel=channel, **options), Path(path))
