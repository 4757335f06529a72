"""Errors the package raises for input it cannot run."""


class CaseError(ValueError):
    """A case file or override that cannot be run; the message names the field."""
