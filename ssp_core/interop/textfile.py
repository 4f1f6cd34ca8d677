"""Text files and bodies as other tools write them: a UTF-8 byte order mark at the start
(Excel's "CSV UTF-8", Windows Notepad) marks the encoding and is not part of the text.

Every reader of a task, motion, batch or 3DSSPP file, and of a request body (JSON, CSV,
3DSSPP), decodes through here, so that the mark is dropped and nothing else is: a U+FEFF
anywhere but the start is kept (and is an error where it does not belong). Before, the
mark stayed glued to a CSV's first column name ("\\ufeffsubject.sex") and every task of
the file failed with an unknown field nobody could see. (RFC 8259 lets a JSON parser
ignore the mark; a sender must not add it, which a file saved by Notepad and sent as it
is does.)
"""

from __future__ import annotations

import codecs
from pathlib import Path
from typing import Any

import orjson

#: for ``open`` and ``Path.read_text``: UTF-8, a leading mark dropped
ENCODING = "utf-8-sig"
BOM = codecs.BOM_UTF8


def decode(raw: bytes) -> str:
    """``raw`` as UTF-8 text without a leading mark (UnicodeDecodeError as bytes.decode)."""
    return raw.decode(ENCODING)


def unmarked(raw: bytes) -> bytes:
    """``raw`` without a leading mark, for a parser that reads bytes (orjson)."""
    return raw[len(BOM) :] if raw.startswith(BOM) else raw


def read_json(path: str | Path) -> Any:
    """A JSON file's value, a leading mark dropped (orjson.JSONDecodeError if it is not
    JSON; OSError if it cannot be read)."""
    return orjson.loads(unmarked(Path(path).read_bytes()))
