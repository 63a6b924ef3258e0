"""Errors the project raises for input it cannot use, runs that fail and results it cannot write.

Every error message names the offending quantity and says what to change, so the CLI can print
it as a one-line message instead of a traceback.
"""


class InputError(ValueError):
    """Input a run cannot use: an option or setting out of its range (a thread count, a
    Courant number, a resolution), an unreadable file, a malformed array."""


class HydraulicInputError(InputError):
    """Input that does not describe a physically possible open-channel flow."""


class SolverError(RuntimeError):
    """A numerical run that failed (no steady state, blow-up); the message says what to change."""


class OutputError(RuntimeError):
    """Results that cannot be written where asked (not a folder, not writable, disk full)."""
