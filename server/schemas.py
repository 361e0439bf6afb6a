"""Request bodies of the REST API (docs/api.md), the error body, and the error statuses each route documents.

Replies are plain JSON dicts built by the services."""

from __future__ import annotations

import re
from datetime import datetime, timezone
from typing import Annotated, Any, Literal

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
    """Naive times are UTC; one whose UTC form is before year 1 or after 9999 is that bound (as a filter, the same)."""
    try:
        return d.replace(tzinfo=timezone.utc) if d.tzinfo is None else d.astimezone(timezone.utc)
    except OverflowError:
        return (datetime.min if d.year == 1 else datetime.max).replace(tzinfo=timezone.utc)


# What a participant's words must hold beyond blanks. Explicit, so that the OpenAPI pattern and the check agree.
BLANKS = "\t\n\v\f\r \x1c-\x1f\x85\xa0\u1680\u2000-\u200a\u2028\u2029\u202f\u205f\u3000\ufeff"
_NO_NUL = "^[^\\u0000]*$"
_NOT_BLANK = f"^[^\\u0000]*[^\\u0000{BLANKS}][^\\u0000]*$"
_HAS_WORDS = re.compile(f"[^{BLANKS}]")


def _words(v: str) -> str:
    if not _HAS_WORDS.search(v):
        raise ValueError("must not be empty or only blanks")
    return v


Str = Annotated[str, AfterValidator(_storable), Field(json_schema_extra={"pattern": _NO_NUL})]
Words = Annotated[str, AfterValidator(_storable), AfterValidator(_words), Field(json_schema_extra={"pattern": _NOT_BLANK})]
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


def _one_input(schema: dict[str, Any]) -> None:
    """The exactly-one-of rule in the schema: one of the three is given and not null."""
    schema["oneOf"] = [{"required": [k], "properties": {k: {"not": {"type": "null"}}}} for k in ("text", "nbest", "acts")]


class TurnCreate(_Body):
    """Exactly one of typed ``text`` (not blank), an ASR ``nbest`` list, or a user-act N-best ``acts``."""

    model_config = ConfigDict(extra="forbid", json_schema_extra=_one_input)
    turn_id: Str = Id
    text: Words | None = None
    nbest: list[Hypothesis] | None = Field(default=None, min_length=1)
    acts: list[ActHypothesis] | None = Field(default=None, min_length=1)

    @model_validator(mode="after")
    def _exactly_one(self) -> "TurnCreate":
        given = [k for k in ("text", "nbest", "acts") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of text, nbest, acts (got {given or 'none'})")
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


class ErrorInfo(BaseModel):
    code: str = Field(description="a machine word, e.g. unknown_session")
    message: str = Field(description="what is wrong, in words")
    details: Any = None


class ErrorBody(BaseModel):
    """The body of every error reply."""

    error: ErrorInfo


_WHY = {
    401: "no admin bearer token", 403: "wrong admin token", 404: "unknown session, turn, condition or snapshot",
    409: "the session has ended, the end questions were answered, or a turn_id was reused with another body",
    410: "the session expired after being idle", 413: "body, text or N-best list too large",
    422: "malformed request", 429: "rate limited (Retry-After says when to try again)",
}


def errors(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` for these error statuses, each with the error body."""
    return {s: {"model": ErrorBody, "description": _WHY[s]} for s in statuses}
