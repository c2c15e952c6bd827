"""A table as data (:class:`Table`): column titles and rows of cells, rendered to markdown in one place.

Every table the package prints is one (:mod:`nlhinf.analysis.tables`, :mod:`nlhinf.analysis.compare`, the
speed and convergence tables, the pages' tables), so a page or a check selects a table and its columns as
data, never by parsing markdown back. Imports nothing of the package, so that every layer may use it.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Table"]


@dataclass(frozen=True)
class Table:
    """A table as data: its column titles and its rows of cells (text, as printed), one cell per column.

    Attributes
    ----------
    columns : tuple of str
    rows : tuple of tuple of str
    """

    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    def __post_init__(self) -> None:
        short = [r for r in self.rows if len(r) != len(self.columns)]
        if short:
            raise ValueError(f"a row of {len(short[0])} cells in a table of {len(self.columns)} columns")

    def markdown(self) -> str:
        """The table in markdown (GitHub's pipe table): the one place a table is written out. A ``|`` in a cell
        (``||qd||``) is escaped, so that the row keeps its columns."""

        def line(cells: tuple[str, ...]) -> str:
            return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

        return "\n".join([line(self.columns), "|---" * len(self.columns) + "|", *(line(r) for r in self.rows)])

    def without(self, *names: str) -> Table:
        """This table without the columns titled ``names``."""
        keep = [i for i, c in enumerate(self.columns) if c not in names]
        return Table(tuple(self.columns[i] for i in keep), tuple(tuple(r[i] for i in keep) for r in self.rows))

    def column(self, name: str) -> tuple[str, ...]:
        """The cells of the column titled ``name``, top to bottom."""
        i = self.columns.index(name)
        return tuple(r[i] for r in self.rows)
