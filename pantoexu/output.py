"""Atomic file writers: a file appears complete or not at all.

Each writer writes to a temporary file in the target folder and renames it into place
(os.replace is atomic on POSIX), so an interrupted run never leaves a half-written
file under the final name.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

_UMASK = os.umask(0)
os.umask(_UMASK)


class OutputError(ValueError):
    """An output folder that cannot be used: one line naming it and why (exit code 2)."""


def output_folder(path: str | Path, option: str = "--out") -> Path:
    """`path` as a folder that exists and can be written to, made if missing; else
    OutputError naming the option, the path and what is wrong with it, before any work."""
    return _writable_folder(Path(path), option, Path(path))


def output_file(path: str | Path, option: str = "--out") -> Path:
    """`path` as a file whose folder exists (made if missing) and can be written to."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{option} {path}: is a folder; give a file name")
    _writable_folder(path.parent, option, path)
    return path


def _writable_folder(folder: Path, option: str, given: Path) -> Path:
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{option} {given}: is a file, not a folder; give a folder to write the results in"
                          if folder == given else f"{option} {given}: {folder} is a file, not a folder")
    for parent in folder.parents:
        if parent.exists() and not parent.is_dir():
            raise OutputError(f"{option} {given}: {parent} is a file, so no folder can be made under it")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".pantoexu-write-test.")
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise OutputError(f"{option} {given}: cannot be written to ({e.strerror or e})") from None
    return folder


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp creates 0600; give the usual file mode
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    return atomic_write_bytes(path, text.encode())


def atomic_write_json(path: str | Path, obj) -> Path:
    return atomic_write_text(path, json.dumps(obj, indent=2) + "\n")


def atomic_save_figure(fig, path: str | Path, **kw) -> Path:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format=Path(path).suffix.lstrip(".") or "png", **kw)
    return atomic_write_bytes(path, buf.getvalue())


def toml_text(data: dict) -> str:
    """A TOML document for `data` (tables, arrays of tables, numbers, booleans, strings and
    arrays of them), such that tomllib.loads(toml_text(data)) == data. Used to write a
    case that was changed in code (pantoexu sweep) as a case file."""
    lines: list[str] = []
    _toml_table(data, [], lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def _toml_key(key: str) -> str:
    bare = key and all(c.isascii() and (c.isalnum() or c in "-_") for c in key)
    return key if bare else json.dumps(key)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)  # Python's repr of int and float (inf, nan included) is valid TOML
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string: JSON's escapes are TOML's
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML value for {type(v).__name__} {v!r}")


def _is_table_array(v) -> bool:
    return isinstance(v, list) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _toml_table(table: dict, path: list[str], lines: list[str]) -> None:
    for k, v in table.items():
        if not isinstance(v, dict) and not _is_table_array(v):
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    for k, v in table.items():
        if isinstance(v, dict):
            lines += ["", "[" + ".".join(_toml_key(p) for p in path + [k]) + "]"]
            _toml_table(v, path + [k], lines)
        elif _is_table_array(v):
            for item in v:
                lines += ["", "[[" + ".".join(_toml_key(p) for p in path + [k]) + "]]"]
                _toml_table(item, path + [k], lines)
