"""Detect a self-excited torsional vibration of the wheelset drive in the motor's signals (numpy only).

The paper's closing remark: the frequency content of the stator current "can be used for monitoring and
identification of self-excited vibration". This package turns that into a detector. It answers: is there a
sustained or growing line in the drive's mechanical band, at which frequency, since when, and how fast does it
grow. ``docs/detect.md`` gives the method with its measured accuracy; each room's docstring gives its steps.

=============  =====================================================================================
room           what it holds
=============  =====================================================================================
``signals``    reading a signal CSV (:func:`read_signals`), the Clarke transforms, the time-grid check,
               the dimensionless demodulated channels (:func:`demodulate`)
``spectral``   the STFT and its noise floor, the supply frequency, the supply lines at k·f_e (tested,
               subtracted, excluded), the candidate line's track and its edge test
``settings``   the settings (:class:`Settings`) resolved on a record, the band as a pair or ``"LO:HI"``,
               the band from a config
``growth``     a line's onset frame, its growth fit with the interval, its onset time
``detection``  :func:`detect`: each channel's line, confidence, the edge candidates, the verdict
``report``     the result records (:class:`Detection`, :class:`ChannelResult`, :class:`Confidence`,
               :class:`Spectrogram`), their JSON form and :func:`write_detection` (the JSONs, the plot)
=============  =====================================================================================

Imports run one way: ``signals``, ``spectral``, ``settings`` and ``growth`` stand alone, ``report`` needs only
numpy, ``detection`` uses them all. Use: ``det = detect(*read_signals(path)); write_detection(out_dir, det)``.
"""
from .detection import UNRESOLVED_FACTOR, Settings, band_from_config, detect, parse_band
from .report import REQUIRED_KEYS, ChannelResult, Confidence, Detection, Spectrogram, json_clean, write_detection
from .signals import ALPHA_BETA_COLUMNS, CHANNELS, GRID_TOLERANCE, MIN_SAMPLES, PHASE_COLUMNS, SPEED_COLUMN, \
    as_signals, check_time, clarke, demodulate, inverse_clarke, read_signals, supply_phase
from .spectral import STATIONARY_DEVIATION, SupplyLine, supply_frequency

__all__ = ["ALPHA_BETA_COLUMNS", "CHANNELS", "GRID_TOLERANCE", "MIN_SAMPLES", "PHASE_COLUMNS", "REQUIRED_KEYS",
           "SPEED_COLUMN", "STATIONARY_DEVIATION", "UNRESOLVED_FACTOR", "ChannelResult", "Confidence", "Detection",
           "Settings", "Spectrogram", "SupplyLine", "as_signals", "band_from_config", "check_time", "clarke",
           "demodulate", "detect", "inverse_clarke", "json_clean", "parse_band", "read_signals", "supply_frequency",
           "supply_phase",
           "write_detection"]
