"""A plain table object (title, columns, rows of strings) that every renderer shares."""

from __future__ import annotations

import math
from dataclasses import dataclass

DASH = "–"


@dataclass(frozen=True)
class Table:
    """What a renderer needs: a title, column headers, rows of already formatted cells, notes.

    key: a short file-friendly name (e.g. "table2"); notes: footnotes shown under the table.
    """

    key: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        repeated = sorted({c for c in self.columns if self.columns.count(c) > 1})
        if repeated:  # a long-format renderer names each cell by its column
            raise ValueError(f"table {self.key!r}: column names repeated: {repeated}")
        for row in self.rows:
            if len(row) != len(self.columns):
                raise ValueError(
                    f"table {self.key!r}: row {row!r} has {len(row)} cells, "
                    f"expected {len(self.columns)}"
                )


def fmt(value: float, digits: int = 2) -> str:
    """A number with ``digits`` decimals, or a dash for NaN/None."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return DASH
    return f"{value:.{digits}f}"


def fmt_mean_std(values, digits: int = 2) -> str:
    """ "mean ± std" (sample std, ddof = 1) of the finite values; "–" when there are none."""
    import numpy as np

    arr = np.asarray(values, dtype=float)
    arr = arr[np.isfinite(arr)]
    if arr.size == 0:
        return DASH
    mean = float(arr.mean())
    if arr.size < 2:
        return f"{mean:.{digits}f} ± {DASH}"
    return f"{mean:.{digits}f} ± {float(arr.std(ddof=1)):.{digits}f}"


def fmt_p(p: float) -> str:
    """A p-value: three significant decimals, "< 0.001" below that."""
    if p is None or math.isnan(p):
        return DASH
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def fmt_share(count: int, total: int) -> str:
    """A share in percent with one decimal, or a dash when total is 0."""
    return DASH if total == 0 else f"{100.0 * count / total:.1f} %"
