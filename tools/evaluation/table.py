"""Paper-style tables: one row per mode, one column per sequence x level."""

import csv
import io
import math

from .runs import KNOWN_LEVELS, KNOWN_MODES


def row_order(labels):
    """Known modes first in the order off, residual, events; then the rest."""
    def key(label):
        base = label.split(" [", 1)[0]
        rank = KNOWN_MODES.index(base) if base in KNOWN_MODES else len(KNOWN_MODES)
        return (rank, label)
    return sorted(set(labels), key=key)


# Sequence name of the per-level summary columns, placed after the others.
SUMMARY_SEQUENCE = "geomean"


def column_order(columns):
    """Columns (sequence, level): by sequence, then none/low/mid/high; the
    summary columns last."""
    def key(col):
        seq, level = col
        rank = KNOWN_LEVELS.index(level) if level in KNOWN_LEVELS else len(KNOWN_LEVELS)
        return (seq == SUMMARY_SEQUENCE, seq, rank, level)
    return sorted(set(columns), key=key)


def column_title(col):
    seq, level = col
    if level in ("", "-"):
        return seq
    if seq in ("", "-"):
        return level
    return f"{seq} {level}"


def fmt(value, digits=3):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.{digits}f}"


class Table:
    """A grid of strings: rows x columns, empty where there is no run."""

    def __init__(self, title, row_header="mode"):
        self.title = title
        self.row_header = row_header
        self.cells = {}

    def set(self, row, col, text):
        self.cells[(row, col)] = text

    @property
    def rows(self):
        return row_order(r for r, _ in self.cells)

    @property
    def columns(self):
        return column_order(c for _, c in self.cells)

    def grid(self):
        """[header] + rows, all strings."""
        cols = self.columns
        out = [[self.row_header] + [column_title(c) for c in cols]]
        for r in self.rows:
            out.append([r] + [self.cells.get((r, c), "") for c in cols])
        return out

    def to_markdown(self):
        grid = self.grid()
        widths = [max(len(row[i]) for row in grid) for i in range(len(grid[0]))]
        lines = [f"**{self.title}**", ""] if self.title else []

        def line(row):
            return "| " + " | ".join(cell.ljust(w) for cell, w in zip(row, widths)) + " |"

        lines.append(line(grid[0]))
        lines.append("|" + "|".join(
            ("-" * (w + 1) + ":") if i else ("-" * (w + 2))
            for i, w in enumerate(widths)) + "|")
        lines.extend(line(row) for row in grid[1:])
        return "\n".join(lines) + "\n"

    def to_csv(self):
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows(self.grid())
        return buf.getvalue()
