"""``runs.csv``: one row per finished run, appended atomically so a killed sweep resumes where it stopped.

Each row is written with a single ``os.write`` of the whole line on an ``O_APPEND`` descriptor,
then ``fsync``: after a crash the file holds whole rows, plus at most one truncated last line,
which :meth:`RunsFile.load` detects (no final newline, or the wrong number of cells) and cuts off.
The header is created with an atomic rename, so it is never partial.
"""

from __future__ import annotations

import csv
import io
import json
import os
import sys
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence


def parse_cell(text: str) -> Any:
    """A CSV cell back as a Python value: ``""`` is None, then int, float, JSON object/list, else text."""
    if text == "":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    if text[0] in "[{":
        try:
            return json.loads(text)
        except ValueError:
            pass
    return text


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(int(value))
    return str(value)


def _line(cells: Sequence[str]) -> bytes:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(cells)
    return buffer.getvalue().encode("utf-8")


class RunsFile:
    """An append-only CSV of run rows with a fixed header.

    Args:
        path: the CSV file; created with the header of the first appended row.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.header: Optional[List[str]] = None
        self.repaired = 0  # bytes of a truncated last line cut off by load()
        self._warned: set = set()

    def load(self) -> List[Dict[str, Any]]:
        """The rows already in the file (none if it does not exist), repairing a truncated last line.

        Bytes after the last newline are a line cut short by a crash: they are truncated away.
        Complete lines whose number of cells differs from the header's are skipped with a warning.
        """
        if not self.path.exists():
            return []
        data = self.path.read_bytes()
        complete = data.rfind(b"\n") + 1
        if complete < len(data):
            self.repaired = len(data) - complete
            with open(self.path, "r+b") as f:
                f.truncate(complete)
                f.flush()
                os.fsync(f.fileno())
        if complete == 0:
            self.path.unlink()
            return []
        reader = csv.reader(data[:complete].decode("utf-8").split("\n")[:-1])
        self.header = next(reader)
        rows = []
        for number, cells in enumerate(reader, start=2):
            if len(cells) != len(self.header):
                print(f"warning: {self.path}:{number}: {len(cells)} cells, expected {len(self.header)}; "
                      "row ignored", file=sys.stderr)
                continue
            rows.append({k: parse_cell(v) for k, v in zip(self.header, cells)})
        return rows

    def append(self, row: Mapping[str, Any]) -> None:
        """Appends ``row`` durably: one ``os.write`` of the full line on an ``O_APPEND`` fd, then ``fsync``.

        Columns the header lacks are dropped (with one warning per column); missing ones are empty.
        """
        if self.header is None:
            if self.path.exists() and self.path.stat().st_size > 0:
                self.load()
            if self.header is None:
                self._create(list(row))
        assert self.header is not None
        for extra in set(row) - set(self.header) - self._warned:
            print(f"warning: {self.path} has no column {extra!r}; its values are not recorded", file=sys.stderr)
            self._warned.add(extra)
        line = _line([_cell(row.get(name)) for name in self.header])
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            written = os.write(fd, line)
            if written != len(line):  # a regular file takes the whole line or the disk is full
                raise OSError(f"{self.path}: short write ({written} of {len(line)} bytes)")
            os.fsync(fd)
        finally:
            os.close(fd)

    def _create(self, header: List[str]) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "wb") as f:
            f.write(_line(header))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        self.header = header
