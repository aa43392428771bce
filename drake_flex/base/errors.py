"""One-line error messages for the command lines.

A message may quote what a user's file holds (Drake's schema errors list
the unknown keys, a YAML error its text): ``first_line`` keeps only the
first unknown key, cut to ``KEY_CHARS``, and cuts any message to
``MAX_CHARS``, so that a scenario path naming another file (a symlink to a
system file, say) never echoes that file's content. A value a message
names (a path, a flag's value) is quoted by ``excerpt``: at most 60
characters, so that what is allowed still fits on the line.
"""

import ast
import re

KEY_CHARS = 20
MAX_CHARS = 200
_UNKNOWN = re.compile(r"The fields \[(.*)\] were unknown to the schema")


def _short(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def excerpt(value, limit: int = 60) -> str:
    """A value as an error message quotes it: at most ``limit``
    characters, its end cut (a 100,000-character path or value is named,
    not echoed)."""
    return _short(str(value), limit)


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
