"""JSON-safe values for storage: numpy scalars/arrays to Python, non-finite floats to None."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

try:
    import orjson
except ImportError:  # optional (the server extra installs it): json.dumps does the same, ~5-10x slower
    orjson = None

_ORJSON = (orjson.OPT_NON_STR_KEYS | orjson.OPT_SERIALIZE_NUMPY) if orjson is not None else 0
_PLAIN = (str, int, bool, type(None))


def clean(x: Any) -> Any:
    """A copy of ``x`` that every JSON column (SQLite JSON, PostgreSQL JSONB) accepts.

    Dispatches on the exact type first, and the containers handle their plain leaves inline: this runs over
    every stored turn and dialogue state (~1000 values a turn).
    """
    t = type(x)
    if t in _PLAIN:
        return x
    if t is float:
        return x if x - x == 0.0 else None  # inf - inf and nan - nan are nan
    if t is dict:
        return _dict(x)
    if t is list or t is tuple:
        return _list(x)
    return _other(x)


def _dict(x: dict) -> dict:
    out = {}
    for k, v in x.items():
        if type(k) is not str:
            k = str(k)
        t = type(v)
        if t is float:
            out[k] = v if v - v == 0.0 else None
        elif t in _PLAIN:
            out[k] = v
        elif t is dict:
            out[k] = _dict(v)
        elif t is list or t is tuple:
            out[k] = _list(v)
        else:
            out[k] = _other(v)
    return out


def _list(x: list | tuple) -> list:
    out = []
    add = out.append
    for v in x:
        t = type(v)
        if t is float:
            add(v if v - v == 0.0 else None)
        elif t in _PLAIN:
            add(v)
        elif t is dict:
            add(_dict(v))
        elif t is list or t is tuple:
            add(_list(v))
        else:
            add(_other(v))
    return out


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


def dumps(obj: Any) -> str:
    """Valid JSON text of a value for a JSON column: non-finite floats as null, numpy as Python values.

    orjson encodes what it can in one pass (NaN and ±inf as null); what it refuses (integers beyond 64 bits,
    objects with ``to_dict``) is encoded member by member, the refused members through ``clean`` and the json
    module, so the rest of a large value still goes through orjson.
    """
    if orjson is None:
        return json.dumps(clean(obj), allow_nan=False)
    try:
        return orjson.dumps(obj, option=_ORJSON).decode()
    except TypeError:
        pass
    t = type(obj)
    if t is dict:
        return "{" + ",".join(json.dumps(str(k)) + ":" + dumps(v) for k, v in obj.items()) + "}"
    if t is list or t is tuple:
        return "[" + ",".join(dumps(v) for v in obj) + "]"
    return json.dumps(clean(obj), allow_nan=False)
