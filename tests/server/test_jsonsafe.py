"""server.jsonsafe: JSON-safe copies (non-finite floats to None, numpy to Python, keys to str) and JSON text."""

from __future__ import annotations

import json
import math

import numpy as np

import pytest

from server import jsonsafe
from server.jsonsafe import clean, dumps


class _HasDict:
    def to_dict(self) -> dict:
        return {"x": np.float32(1.5), 2: float("nan")}


def test_plain_values_and_non_finite_floats() -> None:
    assert clean(1.5) == 1.5 and clean(3) == 3 and clean(True) is True and clean(None) is None and clean("s") == "s"
    for bad in (float("nan"), float("inf"), -float("inf"), np.float64("nan"), np.float32("inf")):
        assert clean(bad) is None
    assert clean([1.0, float("inf"), [float("nan"), 2.0]]) == [1.0, None, [None, 2.0]]
    assert clean({"a": -float("inf"), "b": {"c": float("nan")}}) == {"a": None, "b": {"c": None}}


def test_numpy_containers_keys_and_objects() -> None:
    out = clean({1: (np.int64(3), np.bool_(True)), "arr": np.array([1.0, np.nan]), "ints": np.array([1, 2]),
                 "obj": _HasDict(), "set": {4}, "f": np.float64(2.5)})
    assert out == {"1": [3, True], "arr": [1.0, None], "ints": [1, 2], "obj": {"x": 1.5, "2": None}, "set": [4],
                   "f": 2.5}
    assert type(out["1"][0]) is int and type(out["1"][1]) is bool and type(out["f"]) is float
    json.dumps(out, allow_nan=False)


def test_the_copy_is_new_and_the_input_unchanged() -> None:
    x = {"a": [1.0, [2.0]], "b": (1, 2)}
    y = clean(x)
    assert y == {"a": [1.0, [2.0]], "b": [1, 2]} and y["a"] is not x["a"] and y["a"][1] is not x["a"][1]
    assert x == {"a": [1.0, [2.0]], "b": (1, 2)} and not any(isinstance(v, float) and math.isnan(v) for v in y["a"])


_AWKWARD = {"a": float("nan"), "b": [1.0, float("inf"), np.float64("nan"), np.array([1.0, np.nan]), np.int64(3),
                                     np.float32(2.5)], 3: 2 ** 70, "h": _HasDict(), "t": (1, 2), "s": {4}}


@pytest.mark.parametrize("with_orjson", [True, False])
def test_dumps_is_strict_json_of_the_clean_copy(with_orjson, monkeypatch) -> None:
    """Whatever it is given (here: non-finite floats, numpy, a 70-bit integer, objects), the column's text is
    JSON that a strict parser takes, and it parses to ``clean``'s copy."""
    if not with_orjson:
        monkeypatch.setattr(jsonsafe, "orjson", None)
    txt = dumps(_AWKWARD)
    assert json.loads(txt, parse_constant=lambda c: pytest.fail(f"{c} in the JSON text")) == clean(_AWKWARD)
