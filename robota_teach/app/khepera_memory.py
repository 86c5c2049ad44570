"""The Khepera memory projection: the competence hierarchy, its kNN tables, imported tables."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.knn import MemoryTable
from robota_teach.core.knn.events import MemoryTableImported


@dataclass
class KheperaMemory:
    hierarchy: Hierarchy = field(default_factory=Hierarchy)
    imported: dict[str, MemoryTable] = field(default_factory=dict)

    def tables(self) -> dict[str, MemoryTable]:
        """Every table by competence label (imported tables after taught ones)."""
        return {**self.hierarchy.tables, **self.imported}


class KheperaMemoryAdapter:
    robot = "khepera"

    def start(self) -> KheperaMemory:
        return KheperaMemory()

    def apply(self, state: KheperaMemory, stored: StoredEvent) -> KheperaMemory:
        event = stored.event
        if isinstance(event, MemoryTableImported):
            _import_rows(state, event)
        else:
            state.hierarchy.apply(stored)
        return state

    def dump(self, state: KheperaMemory) -> dict[str, Any]:
        return {"hierarchy": state.hierarchy.to_state(),
                "imported": {k: t.to_state() for k, t in sorted(state.imported.items())}}

    def load(self, data: dict[str, Any]) -> KheperaMemory:
        imported = {k: MemoryTable.from_state(v) for k, v in data["imported"].items()}
        return KheperaMemory(Hierarchy.from_state(data["hierarchy"]), imported)


ADAPTER = KheperaMemoryAdapter()


def _import_rows(state: KheperaMemory, event: MemoryTableImported) -> None:
    if event.competence in state.hierarchy.tables:
        raise ValidationError(f"{event.competence!r} is a taught competence; import into "
                              "another label")
    table = state.imported.get(event.competence)
    if table is None:
        table = state.imported[event.competence] = MemoryTable(event.feature_names)
    elif table.feature_names != tuple(event.feature_names):
        raise ValidationError(f"table {event.competence!r} has other features")
    table.add_many(event.matrix(), event.labels)
