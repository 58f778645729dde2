"""A dataset's report: one self-contained HTML page (:func:`write_report`, ``cmsim report DIR -o FILE.html``).

The page describes a dataset without anything beyond itself: its scenario, the
records per class, operating point and split, example waveforms, spectra,
envelope spectra and feature distributions per class (PNG figures embedded as
base64 ``data:`` URIs), and every file with its size and SHA-256. Styles are
inline; the page needs no script and loads nothing from elsewhere.
"""

from .page import build_report, check_report_path, write_report

__all__ = ["build_report", "check_report_path", "write_report"]
