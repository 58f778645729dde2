"""Features of records: statistics, spectra, harmonics, envelope lines and gear metrics."""

from .envelope import envelope_line_amplitudes, envelope_signal, envelope_spectrum
from .extract import BEARING_KEYS, FeatureOptions, MeshLines, extract_features, feature_definitions
from .resonance import contact_loss_fraction, dte_fluctuation_rms, dynamic_factor, resonance_figures
from .spectrum import amplitude_spectrum, gear_mesh_amplitudes, harmonic_amplitudes, line_amplitudes
from .statistics import waveform_statistics
from .tsa import gear_metrics, rising_edges, time_synchronous_average, tsa_components

__all__ = [
    "BEARING_KEYS",
    "FeatureOptions",
    "MeshLines",
    "amplitude_spectrum",
    "contact_loss_fraction",
    "dte_fluctuation_rms",
    "dynamic_factor",
    "envelope_line_amplitudes",
    "envelope_signal",
    "envelope_spectrum",
    "extract_features",
    "feature_definitions",
    "gear_mesh_amplitudes",
    "gear_metrics",
    "harmonic_amplitudes",
    "line_amplitudes",
    "resonance_figures",
    "rising_edges",
    "time_synchronous_average",
    "tsa_components",
    "waveform_statistics",
]
