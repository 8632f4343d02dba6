"""Make invisible characters visible: C0 and C1 controls, DEL and bidirectional overrides.

Claim text is shown in the HTML and Markdown reports exactly as written, except for the
characters that would act instead of showing: an ANSI escape, a backspace, or a right-to-left
override that makes `reproduced` read as something else (the "Trojan Source" trick). Each is
shown as its escape, `\\x1b` or `\\u202e`, so a reader sees that it is there.
"""

from __future__ import annotations

import re

__all__ = ["INVISIBLE", "show_controls"]

#: C0 controls but tab, newline and carriage return (whitespace, harmless), DEL, C1 controls,
#: the Arabic letter mark, left-to-right / right-to-left marks, bidi embeddings, overrides
#: and isolates.
INVISIBLE = re.compile(
    "[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\u061c\u200e\u200f\u202a-\u202e\u2066-\u2069]"
)


def _escape(match: re.Match[str]) -> str:
    code = ord(match[0])
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def show_controls(text: str) -> str:
    """Return `text` with every invisible control character replaced by its visible escape."""
    return INVISIBLE.sub(_escape, text)
