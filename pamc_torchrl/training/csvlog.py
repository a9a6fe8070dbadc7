"""A small CSV metrics log that survives resumes."""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

__all__ = ["CsvLogger", "read_csv_log"]

ITERATION_FIELD = "iteration"


class CsvLogger:
    """Appends one row per iteration to a CSV file with a fixed header.

    On resume, rows past the checkpoint's iteration (written after the last checkpoint of the
    interrupted run) are dropped, so the log matches the state the run continues from.

    Args:
        path: the CSV file.
        fields: column names; the first should be ``"iteration"``.
        resume_iteration: ``None`` starts a new log (overwriting); an int keeps the existing
            rows with ``iteration <= resume_iteration``.

    Examples:
        >>> log = CsvLogger("/tmp/m.csv", ["iteration", "loss"])  # doctest: +SKIP
        >>> log.write({"iteration": 1, "loss": 0.5})  # doctest: +SKIP
    """

    def __init__(self, path: str | os.PathLike, fields: Sequence[str], resume_iteration: int | None = None) -> None:
        self.path = Path(path)
        self.fields = list(fields)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        kept: list[dict[str, str]] = []
        if resume_iteration is not None and self.path.is_file():
            with self.path.open(newline="") as f:
                reader = csv.DictReader(f)
                if reader.fieldnames and list(reader.fieldnames) != self.fields:
                    missing = sorted(set(self.fields) - set(reader.fieldnames))
                    extra = sorted(set(reader.fieldnames) - set(self.fields))
                    raise ValueError(f"{self.path} has other columns than this run logs (missing {missing}, "
                                     f"extra {extra}); resume with the same recipe version or a new output_dir")
                kept = [row for row in reader if int(float(row[ITERATION_FIELD])) <= resume_iteration]
        with self.path.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.fields)
            writer.writeheader()
            writer.writerows(kept)

    def write(self, row: Mapping[str, float | int | str]) -> None:
        """Appends a row; missing fields are left empty, unknown ones are an error."""
        unknown = sorted(set(row) - set(self.fields))
        if unknown:
            raise KeyError(f"fields {unknown} are not columns of {self.path} ({self.fields})")
        clean = {k: ("" if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()}
        with self.path.open("a", newline="") as f:
            csv.DictWriter(f, fieldnames=self.fields).writerow(clean)


def read_csv_log(path: str | os.PathLike) -> dict[str, list[float]]:
    """Columns of a CSV log as float lists (empty cells become NaN)."""
    with Path(path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    return {k: [float(r[k]) if r[k] not in ("", None) else math.nan for r in rows] for k in rows[0]}
