"""The single exception type raised for bad input files."""


class InputError(Exception):
    """Bad or missing input; str(e) is a one-line message for the user."""
