"""Operations: health check and Prometheus metrics."""

from __future__ import annotations

from fastapi import APIRouter, Depends, Request
from fastapi.responses import JSONResponse, Response
from prometheus_client import CONTENT_TYPE_LATEST
from sqlalchemy import text

from server.auth import bearer, check_admin
from server.schemas import errors

router = APIRouter(tags=["ops"])


@router.get("/healthz", responses={200: {"description": "the database answers"},
                                    503: {"description": "the database does not answer",
                                          "content": {"application/json": {}}}})
def healthz(request: Request) -> JSONResponse:
    try:
        with request.app.state.trials.db.read.begin() as s:
            s.execute(text("SELECT 1"))
    except Exception as e:  # the check itself must answer, with the cause
        return JSONResponse({"status": "error", "database": f"error: {type(e).__name__}"}, status_code=503)
    return JSONResponse({"status": "ok", "database": "ok"})


@router.get("/metrics", response_class=Response, responses={
    200: {"description": "Prometheus text format", "content": {"text/plain": {"schema": {"type": "string"}}}},
    **errors(401, 403)}, dependencies=[Depends(bearer)])
def metrics(request: Request) -> Response:
    """Prometheus metrics; they count sessions per condition, so they need the admin token unless
    ``SOCIALDM_METRICS_PUBLIC=1``."""
    if not request.app.state.settings.metrics_public:
        check_admin(request)
    return Response(request.app.state.trials.metrics.render(), media_type=CONTENT_TYPE_LATEST)
