"""Alarm levels of vibration features from healthy records, and how early they catch faults.

A condition-monitoring engineer sets alarm levels on features (GMF harmonic
amplitudes, sidebands, envelope amplitudes, RMS, FM4, ...) from healthy
records and needs to know how the levels move with the load and what they
detect. This package works on any features table (pandas DataFrame, one row
per record, a ``fault_type`` label with ``"healthy"`` for healthy records):

* :func:`alarm_levels` -- a level per feature and bin of an operating point
  (``torque_nm`` by default) and the single pooled level, by ``sigma``
  (mean + k std), ``percentile`` or ``extreme`` (extreme-value fit), each
  with a confidence interval of the true level (:mod:`.stats`);
* :func:`detection_rates` -- detection rate of each fault class and
  false-alarm rate, per feature and bin, with per-bin and single levels;
  :func:`level_gain` -- what the load-dependent levels gain;
* :func:`holdout_split`, :func:`false_alarm_rates` -- healthy records held out of the levels
  (per bin, whole groups) and the false-alarm rates measured on them, which the in-sample
  rates underestimate;
* :func:`plot_feature_levels`, :func:`plot_detection_heatmap`,
  :func:`plot_harmonics_vs_load` -- figures;
* :func:`threshold_study` -- all of it, written to a folder.
"""

from .levels import LEVEL_COLUMNS, METHODS, alarm_levels, holdout_split
from .plots import plot_detection_heatmap, plot_feature_levels, plot_harmonics_vs_load
from .rates import FALSE_ALARM_COLUMNS, GAIN_COLUMNS, RATE_COLUMNS, detection_rates, false_alarm_rates, level_gain
from .report import ThresholdReport, default_features, threshold_study
from .stats import LevelEstimate, extreme_level, percentile_level, sigma_level

__all__ = [
    "FALSE_ALARM_COLUMNS",
    "GAIN_COLUMNS",
    "LEVEL_COLUMNS",
    "METHODS",
    "RATE_COLUMNS",
    "LevelEstimate",
    "ThresholdReport",
    "alarm_levels",
    "default_features",
    "detection_rates",
    "extreme_level",
    "false_alarm_rates",
    "holdout_split",
    "level_gain",
    "percentile_level",
    "plot_detection_heatmap",
    "plot_feature_levels",
    "plot_harmonics_vs_load",
    "sigma_level",
    "threshold_study",
]
