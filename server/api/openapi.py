"""The OpenAPI schema of the running trial: the generic request models narrowed to what this trial accepts
(its consent version, conditions, scenarios and input limits), so that a schema-valid request is one it takes;
and the check that refuses query parameters the schema does not give."""

from __future__ import annotations

import re
from typing import Any
from urllib.parse import parse_qsl

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from server.errors import error_response
from server.service import TrialService


def _one_of(values: list[str], nullable: bool) -> dict[str, Any]:
    choice = {"type": "string", "enum": values}
    return {"anyOf": [choice, {"type": "null"}]} if nullable else choice


def narrow(schema: dict[str, Any], trials: TrialService) -> dict[str, Any]:
    """``schema`` with the trial's own choices and limits written into the request bodies."""
    c = trials.config
    models = schema["components"]["schemas"]
    create = models["SessionCreate"]
    props = create["properties"]
    props["condition"] = _one_of([x.name for x in c.conditions], True)
    props["scenario_id"] = _one_of([x.id for x in c.scenarios], True)
    props["consent_version"] = _one_of([c.consent.version], not c.consent.required)
    if c.consent.required:
        create["required"] = sorted({*create.get("required", []), "consent_version"})
    turn = models["TurnCreate"]["properties"]
    for branch in turn["text"]["anyOf"]:
        if branch.get("type") == "string":
            branch["maxLength"] = trials.max_text_chars
    for key in ("nbest", "acts"):
        for branch in turn[key]["anyOf"]:
            if branch.get("type") == "array":
                branch["maxItems"] = trials.max_nbest
    models["Hypothesis"]["properties"]["transcript"]["maxLength"] = trials.max_text_chars
    return schema


def install(app: FastAPI, trials: TrialService) -> None:
    """Serve the narrowed schema at ``/openapi.json`` (FastAPI's documented way to extend it)."""
    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            app.openapi_schema = narrow(get_openapi(title=app.title, version=app.version,
                                                    description=app.description, routes=app.routes), trials)
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]



class KnownQuery:
    """ASGI middleware: a query parameter the route does not declare is 422 (``?conditon_id=2`` would otherwise
    export every condition). Requests without a query string, the participant's hot path, pass untouched."""

    def __init__(self, app: Any, api: FastAPI) -> None:
        self.app = app
        self.api = api
        self._allowed: list[tuple[re.Pattern, dict[str, frozenset[str]]]] | None = None

    def allowed(self) -> list[tuple[re.Pattern, dict[str, frozenset[str]]]]:
        """Per path template of the schema (as a regex): method → the query parameter names it gives."""
        if self._allowed is None:
            self._allowed = [(re.compile("^" + re.sub(r"\\\{[^/]+?\\\}", "[^/]+", re.escape(path)) + "$"),
                              {m.upper(): frozenset(p["name"] for p in op.get("parameters", []) if p["in"] == "query")
                               for m, op in ops.items()})
                             for path, ops in self.api.openapi()["paths"].items()]
        return self._allowed

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] == "http" and scope.get("query_string"):
            unknown = self._unknown(scope)
            if unknown is not None:
                resp = error_response(422, "unknown_query_parameter", f"query: unknown parameter {unknown!r}",
                                      {"parameter": unknown})
                await resp(scope, receive, send)
                return
        await self.app(scope, receive, send)

    def _unknown(self, scope: Any) -> str | None:
        """The first query parameter the matched API operation does not declare (None off the API)."""
        for pattern, methods in self.allowed():
            if pattern.match(scope["path"]):
                names = methods.get(scope["method"])
                if names is None:  # a wrong method: the router's 405 says so
                    return None
                given = [k for k, _ in parse_qsl(scope["query_string"].decode("latin-1"), keep_blank_values=True)]
                return next((k for k in given if k not in names), None)
        return None
