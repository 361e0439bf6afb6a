"""JSON-safe values for storage: numpy scalars/arrays to Python, non-finite floats to None."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

_PLAIN = (str, int, bool, type(None))


def clean(x: Any) -> Any:
    """A copy of ``x`` that every JSON column (SQLite JSON, PostgreSQL JSONB) accepts.

    Dispatches on the exact type first: this runs over every stored turn and dialogue state.
    """
    t = type(x)
    if t in _PLAIN:
        return x
    if t is float:
        return x if math.isfinite(x) else None
    if t is dict:
        return {k if type(k) is str else str(k): clean(v) for k, v in x.items()}
    if t is list or t is tuple:
        return [clean(v) for v in x]
    return _other(x)


def _other(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        if x.dtype.kind in "iub" or (x.dtype.kind == "f" and bool(np.isfinite(x).all())):
            return x.tolist()
        return clean(x.tolist())
    if isinstance(x, dict):
        return {str(k): clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, set, frozenset)):
        return [clean(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        f = float(x)
        return f if math.isfinite(f) else None
    if isinstance(x, str):
        return x
    if hasattr(x, "to_dict"):
        return clean(x.to_dict())
    return str(x)
