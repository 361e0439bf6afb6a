"""Request bodies of the REST API (docs/api.md); replies are plain JSON dicts built by the services."""

from __future__ import annotations

import re
from datetime import datetime, timezone
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, model_validator


def _storable(v: str) -> str:
    """Text every database stores: no NUL, no lone UTF-16 surrogates (which have no UTF-8 form)."""
    if "\x00" in v:
        raise ValueError("must not contain NUL characters")
    try:
        v.encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError("must be valid Unicode text (no lone surrogates)") from None
    return v


def _integer(v: object) -> object:
    """A JSON integer only: ``true``, ``1.0`` and ``"1"`` are not the number 1 here."""
    if type(v) is not int:
        raise ValueError("must be the integer 1 or -1")
    return v


def _iso_text(v: object) -> object:
    """A date-time filter is ISO 8601 text: a bare number (``0.5``) is not read as seconds since 1970."""
    if isinstance(v, str) and not re.match(r"\d{4}-\d{2}-\d{2}", v):
        raise ValueError("must be an ISO 8601 date-time such as 2026-01-31T00:00:00Z")
    return v


def _utc(d: datetime) -> datetime:
    """Naive times are UTC; a time whose UTC form is out of range is refused, not a server error."""
    try:
        return d.replace(tzinfo=timezone.utc) if d.tzinfo is None else d.astimezone(timezone.utc)
    except OverflowError:
        raise ValueError("date-time out of range") from None


Str = Annotated[str, AfterValidator(_storable)]
Timestamp = Annotated[datetime, BeforeValidator(_iso_text), AfterValidator(_utc)]
Id = Field(min_length=1, max_length=128)


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid")


class SessionCreate(_Body):
    participant_id: Str | None = Field(default=None, min_length=1, max_length=256)
    condition: Str | None = Field(default=None, max_length=64)
    scenario_id: Str | None = Field(default=None, max_length=64)
    consent_version: Str | None = Field(default=None, max_length=64)


Probability = Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False, strict=True)]  # true is not 1.0


class Hypothesis(_Body):
    transcript: Str
    confidence: Probability


class ActHypothesis(_Body):
    acts: Str = Field(max_length=2000)
    score: Probability


class TurnCreate(_Body):
    """Exactly one of typed ``text``, an ASR ``nbest`` list, or a user-act N-best ``acts``."""

    turn_id: Str = Id
    text: Str | None = None
    nbest: list[Hypothesis] | None = None
    acts: list[ActHypothesis] | None = None

    @model_validator(mode="after")
    def _exactly_one(self) -> "TurnCreate":
        given = [k for k in ("text", "nbest", "acts") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of text, nbest, acts (got {given or 'none'})")
        if self.nbest is not None and not self.nbest:
            raise ValueError("nbest must not be empty")
        if self.acts is not None and not self.acts:
            raise ValueError("acts must not be empty")
        return self

    @property
    def kind(self) -> str:
        return "text" if self.text is not None else ("nbest" if self.nbest is not None else "acts")


class AppraisalCreate(_Body):
    feedback_id: Str = Id
    value: Annotated[Literal[1, -1], BeforeValidator(_integer)]


class EndCreate(_Body):
    task_success: bool | None = None
    rating: int | None = Field(default=None, ge=1, le=5)
    comment: Str | None = Field(default=None, max_length=5000)


class SnapshotCreate(_Body):
    label: Str | None = Field(default=None, max_length=200)


class RollbackCreate(_Body):
    snapshot_id: int = Field(ge=1, le=2**31 - 1)
