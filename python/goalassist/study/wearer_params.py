"""The simulated wearer's parameters a study may override or sweep, with their ranges.

The table is the wearer's own (`goalassist.wearer.PARAMETERS`: name, valid range, unit,
source, description).
"""

from __future__ import annotations

from typing import NamedTuple

from ..wearer import PARAMETERS


class Parameter(NamedTuple):
    name: str
    low: float
    high: float
    unit: str
    source: str
    description: str


def _table() -> dict:
    return {p.name: Parameter(p.name, float(p.low), float(p.high), p.unit, p.source, p.description) for p in PARAMETERS}


WEARER_PARAMETERS = _table()
