"""Errors the user can act on (reported by ``hlpm`` as one line, exit code 2)."""


class CaseError(ValueError):
    """A case file or override that cannot be run; the message names the field."""
