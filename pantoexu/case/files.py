"""Reading a TOML file as a case's document: one-line CaseError for what cannot be read."""
from __future__ import annotations

import re
import tomllib
from pathlib import Path

from .schema import CaseError


def read_toml(path: str | Path) -> dict:
    """A TOML file's document, one-line CaseError for what cannot be read as one."""
    file = str(path)
    try:
        text = Path(path).read_bytes().decode("utf-8")
        return tomllib.loads(text)
    except FileNotFoundError:
        raise CaseError(file, "<file>", file, "file not found") from None
    except IsADirectoryError:
        raise CaseError(file, "<file>", file, "is a folder; give a case file (.toml)") from None
    except UnicodeDecodeError as e:
        raise CaseError(file, "<file>", f"byte 0x{e.object[e.start]:02x} at offset {e.start}",
                        "a case file is TOML text in UTF-8 (save it as UTF-8)") from None
    except OSError as e:
        raise CaseError(file, "<file>", file, f"cannot be read: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        where = re.search(r"\(at line (\d+), column (\d+)\)", str(e))
        what = str(e)[:where.start()].strip() if where else str(e)
        raise CaseError(file, "<syntax>", f"line {where[1]}, column {where[2]}" if where else "the file",
                        f"not valid TOML: {what}") from None
