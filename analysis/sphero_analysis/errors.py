"""Exceptions whose messages are meant for the person running the analysis.

Each names the file, the task or the quantity concerned, so that a failed figure or a wrong
input can be traced without a debugger.
"""


class AnalysisError(Exception):
    """Base class: every error the analysis raises on purpose."""


class NotAnArchiveError(AnalysisError):
    """The input is not a sphero sweep archive or task result (or is an incomplete one)."""


class MixedModelError(AnalysisError):
    """Inputs that simulate different models (other size ratio, dt, ...) were given together."""


class MissingDataError(AnalysisError):
    """A figure or fit lacks the tasks or quantities it needs; the message says which."""
