"""Markdown for the study report: numbers as the report writes them, and its tables.

Percentages, rates with their 95 % intervals, p values, plain numbers (``n/a`` for a missing
or non-finite one), pipe tables, and the words for a change and a count. Kept apart from the
report and its sections so that both write every number the same way; nothing here knows of
a study.
"""

from __future__ import annotations

import numpy as np


def _pct(x) -> str:
    return "n/a" if x is None else f"{100 * x:.0f}%"


def _rate(r) -> str:
    return f"{_pct(r['estimate'])} ({100 * r['low']:.0f}-{100 * r['high']:.0f})"


def _p(p) -> str:
    if p is None or (isinstance(p, float) and not np.isfinite(p)):
        return "n/a"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def _f(x, fmt=".2f") -> str:
    return "n/a" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, fmt)


def _table(header, rows) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return lines + [""]


def _change(before: float, after: float, tol: float = 1e-9) -> str:
    return "raised" if after > before + tol else "lowered" if after < before - tol else "did not change"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _ci(r) -> str:
    return f"{100 * r['low']:.0f}-{100 * r['high']:.0f}"


def _pooled_cell(rates: dict, j: int) -> str:
    """A pooled rate, its cluster-aware interval, then the bootstrap and Clopper-Pearson ones."""
    boot = rates.get("pooled_bootstrap", rates["pooled"])
    return f"{_rate(rates['pooled'][j])}; bootstrap {_ci(boot[j])}; CP {_ci(rates['pooled_cp'][j])}"


def _iqr(s) -> str:
    return "n/a" if s is None else f"{_f(s['median'])} ({_f(s['q1'])}-{_f(s['q3'])})"
