"""One-line error messages for the command lines.

A message may quote what a user's file holds (Drake's schema errors list
the unknown keys, a YAML error its text): ``first_line`` keeps only the
first unknown key, cut to ``KEY_CHARS``, and cuts any message to
``MAX_CHARS``, so that a scenario path naming another file (a symlink to a
system file, say) never echoes that file's content. A value a message
names (a path, a flag's value) is quoted by ``excerpt``: at most 100
characters, its middle cut, so that what is allowed still fits on the
line.
"""

import ast
import re

KEY_CHARS = 20
MAX_CHARS = 200
EXCERPT_CHARS = 100  # a quoted value: a whole path of ordinary length
_UNKNOWN = re.compile(r"The fields \[(.*)\] were unknown to the schema")


def _short(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def excerpt(value, limit: int = EXCERPT_CHARS) -> str:
    """A value (a path, a flag's value) as an error message quotes it: at
    most ``limit`` characters, its middle cut so that a path keeps its
    start and its file's name (a 100,000-character value is named, not
    echoed)."""
    text = str(value)
    if len(text) <= limit:
        return text
    head = (limit - 3) // 2
    return text[:head] + "..." + text[len(text) - (limit - 3 - head):]


def first_line(err: BaseException) -> str:
    """The first line of an exception's message (its type if empty),
    with unknown keys and length bounded (see the module doc)."""
    lines = str(err).strip().splitlines()
    line = lines[0] if lines else type(err).__name__
    match = _UNKNOWN.search(line)
    if match:
        try:
            keys = [str(k) for k in ast.literal_eval(f"[{match.group(1)}]")]
        except (ValueError, SyntaxError):
            keys = []
        more = f" (and {len(keys) - 1} more)" if len(keys) > 1 else ""
        what = (f"unknown key {_short(keys[0], KEY_CHARS)!r}{more}" if keys
                else "unknown keys")
        line = line[: match.start()] + what + line[match.end():]
    return _short(line, MAX_CHARS)
