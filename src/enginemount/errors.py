"""Exceptions that the command line turns into one clear line and exit code 2."""

__all__ = ["EngineMountError", "ProblemError", "ModelError"]


class EngineMountError(Exception):
    """Base class of every error caused by the user's input, not by a bug."""


class ProblemError(EngineMountError):
    """A problem file or a parameter is invalid.

    Parameters
    ----------
    path : str
        Key path of the offending entry, e.g. ``engine.cylinders[3].piston_mass``.
    message : str
        What is wrong with it.
    """

    def __init__(self, path: str, message: str):
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}" if path else message)

    def __reduce__(self):
        # pickled with its two arguments, so that it crosses a process boundary intact
        return (type(self), (self.path, self.message))


class ModelError(EngineMountError):
    """A model cannot be analysed, e.g. its mass matrix is singular at some time."""
