"""Exceptions that the command line turns into one clear line and exit code 2."""

__all__ = ["EngineMountError", "ProblemError", "ModelError", "EXIT_OK", "EXIT_INTERNAL_ERROR",
           "EXIT_USER_ERROR", "EXIT_NOT_CONVERGED", "EXIT_INTERRUPTED"]

#: Exit codes of the command line (``docs/cli.md``).
EXIT_OK = 0
#: A bug, not a user mistake: please report it.
EXIT_INTERNAL_ERROR = 1
#: A user mistake: one line naming the key or option, nothing written.
EXIT_USER_ERROR = 2
#: Results written, but not converged or not verified.
EXIT_NOT_CONVERGED = 3
#: Interrupted (SIGINT): nothing written.
EXIT_INTERRUPTED = 130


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
