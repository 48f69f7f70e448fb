"""The sweep's candidates as a Qt table model and the filtering proxy in front of it.

The model sorts itself with numpy on the columns' numeric keys (a sweep has tens of
thousands of candidates: a comparison callback per pair would take a second), keeping
candidates without a value last in either order; the proxy hides the failed candidates and
passes sorting on to the model. Rows are positions in the sorted order; `candidate(row)` and
`row_of(candidate)` convert."""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import QAbstractTableModel, QSortFilterProxyModel, Qt
from PySide6.QtGui import QColor, QFont

from ..sweep_data import STATUS_TEXT, columns

_R = Qt.ItemDataRole
_STATUS_COLOUR = {"failed": QColor("#b00020"), "over_limit": QColor("#b36b00"),
                  "": QColor("#777777")}
_NUMBER_ALIGN = Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter


class SweepTableModel(QAbstractTableModel):
    """`set_table(table)` with a SweepTable (or None for an empty model)."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self._bold = QFont()
        self._bold.setBold(True)
        self.set_table(None)

    def set_table(self, table) -> None:
        self.beginResetModel()
        self.table = table
        self.columns = columns(table) if table is not None else []
        n = table.n_candidates if table is not None else 0
        self.order = np.arange(n)            # row -> candidate
        self.rows = np.arange(n)             # candidate -> row
        self.status = table.status if table is not None else np.zeros(0, dtype=str)
        self.reason = table.reason if table is not None else np.zeros(0, dtype=str)
        self.best = {i for _, i, _ in table.best} if table is not None else set()
        self.endResetModel()

    def candidate(self, row: int) -> int:
        return int(self.order[row])

    def row_of(self, candidate: int) -> int:
        return int(self.rows[candidate])

    def column_of(self, header: str) -> int:
        return [c.header for c in self.columns].index(header)

    def rowCount(self, parent=None):
        return 0 if parent is not None and parent.isValid() else len(self.order)

    def columnCount(self, parent=None):
        return 0 if parent is not None and parent.isValid() else len(self.columns)

    def headerData(self, section, orientation, role=_R.DisplayRole):
        if orientation != Qt.Orientation.Horizontal or not 0 <= section < len(self.columns):
            return None
        if role == _R.DisplayRole:
            return self.columns[section].header
        if role == _R.ToolTipRole:
            return self.columns[section].tooltip
        return None

    def data(self, index, role=_R.DisplayRole):
        if not index.isValid():
            return None
        i, col = int(self.order[index.row()]), self.columns[index.column()]
        if role == _R.DisplayRole:
            v = col.values[i]
            if col.kind == "number":
                return f"{v:.4g}" if np.isfinite(v) else "—"
            if col.kind == "status":
                return STATUS_TEXT.get(str(v), str(v))
            return str(v)
        if role == _R.ToolTipRole:
            return self.reason[i] or None
        if role == _R.TextAlignmentRole and col.kind in ("number", "index"):
            return _NUMBER_ALIGN
        if role == _R.ForegroundRole and col.kind == "status":
            return _STATUS_COLOUR.get(str(self.status[i]))
        if role == _R.FontRole and i in self.best:
            return self._bold
        return None

    def sort(self, column, order=Qt.SortOrder.AscendingOrder):
        if not 0 <= column < len(self.columns):
            return
        keys = self.columns[column].keys
        self.layoutAboutToBeChanged.emit()
        before = self.persistentIndexList()
        held = [(int(self.order[ix.row()]), ix.column()) for ix in before]
        signed = -keys if order == Qt.SortOrder.DescendingOrder else keys
        self.order = np.argsort(signed, kind="stable")        # NaN sorts last
        self.rows = np.empty_like(self.order)
        self.rows[self.order] = np.arange(len(self.order))
        self.changePersistentIndexList(before, [self.index(int(self.rows[i]), c) for i, c in held])
        self.layoutChanged.emit()


class SweepProxy(QSortFilterProxyModel):
    """Hides the failed candidates on `set_hide_failed(True)`; sorting is the model's."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.hide_failed = False

    def set_hide_failed(self, hide: bool) -> None:
        self.beginFilterChange()
        self.hide_failed = bool(hide)
        self.endFilterChange(QSortFilterProxyModel.Direction.Rows)

    def filterAcceptsRow(self, row, parent):
        model = self.sourceModel()
        return not (self.hide_failed and model.status[model.order[row]] == "failed")

    def sort(self, column, order=Qt.SortOrder.AscendingOrder):
        self.sourceModel().sort(column, order)

    def candidate(self, row: int) -> int:
        """The candidate number shown in proxy row `row`."""
        return self.sourceModel().candidate(self.mapToSource(self.index(row, 0)).row())

    def row_of(self, candidate: int) -> int:
        """The proxy row of `candidate` (-1 when it is hidden)."""
        model = self.sourceModel()
        return self.mapFromSource(model.index(model.row_of(candidate), 0)).row()
