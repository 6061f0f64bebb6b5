"""Exception types of the application layer and their exit codes.

A :class:`UserError` is a mistake in what the user gave (a file, a key, a value): the
command line prints its one-line message and exits with code 2. A :class:`ModelError`
is a model that cannot go on (an FMU's solver fails, say): one line with the model's own
message, exit code 1. Anything else that escapes a command is an internal failure (exit
code 1, the traceback with ``--debug``).
"""

from __future__ import annotations

__all__ = ["UserError", "InputError", "ModelError", "EXIT_OK", "EXIT_INTERNAL", "EXIT_USER"]

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_USER = 2


class UserError(Exception):
    """A user mistake; the message is one line that says what to change."""


class ModelError(Exception):
    """A model that cannot go on; the message is one line naming the model, the time and
    the model's own reason."""


class InputError(UserError):
    """A bad value in an input file.

    Parameters
    ----------
    file : str
        The file that holds the value (or ``"--set"`` for a command-line override).
    key : str
        Dotted key, e.g. ``"coil.R_c"``.
    value : object
        The offending value (``None`` when the key is missing).
    allowed : str
        What is allowed, e.g. ``"a number > 0 (ohm)"``.

    Examples
    --------
    >>> print(InputError("s.toml", "coil.R_c", -1.0, "a number > 0 (ohm)"))
    s.toml: coil.R_c = -1.0 is not allowed: expected a number > 0 (ohm)
    """

    def __init__(self, file: str, key: str, value: object, allowed: str, *, missing: bool = False):
        self.file, self.key, self.value, self.allowed = str(file), key, value, allowed
        if missing:
            msg = f"{file}: required key {key} is missing: expected {allowed}"
        else:
            msg = f"{file}: {key} = {value!r} is not allowed: expected {allowed}"
        super().__init__(msg)
