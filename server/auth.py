"""Admin authentication: ``Authorization: Bearer <SOCIALDM_ADMIN_TOKEN>`` (401 missing, 403 wrong)."""

from __future__ import annotations

import hmac

from fastapi import Request

from server.errors import Forbidden, Unauthorized


def require_admin(request: Request) -> None:
    """Dependency of every admin route."""
    header = request.headers.get("authorization", "")
    scheme, _, token = header.partition(" ")
    if not header or scheme.lower() != "bearer" or not token.strip():
        raise Unauthorized("an admin bearer token is required", code="missing_token")
    expected = request.app.state.settings.admin_token or ""
    if not expected or not hmac.compare_digest(token.strip().encode(), expected.encode()):
        raise Forbidden("the admin token is wrong", code="wrong_token")
