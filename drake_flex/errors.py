"""One-line error messages for the command lines."""


def first_line(err: BaseException) -> str:
    """The first line of an exception's message (its type if empty)."""
    lines = str(err).strip().splitlines()
    return lines[0] if lines else type(err).__name__
