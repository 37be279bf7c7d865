"""granmod's exceptions. Every error the Rust library reports arrives as one of these, with the
command line's own message; ``file`` and ``line`` say where, when the error concerns a file."""

from __future__ import annotations


class GranmodError(Exception):
    """The base of every granmod error."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None):
        super().__init__(message)
        #: The file the error concerns, when it concerns one.
        self.file = file
        #: The 1-based line of that file (0: the file as a whole), when known.
        self.line = line


class DumpError(GranmodError):
    """An input file could not be read, or is not what was expected (names file and line)."""


class ConfigError(GranmodError, ValueError):
    """A configuration that cannot be: an unknown key, a value of the wrong type or range."""


class InputError(GranmodError, ValueError):
    """Data that does not fit the request (arrays of the wrong shape, a degenerate cell, ...)."""


__all__ = ["GranmodError", "DumpError", "ConfigError", "InputError"]
