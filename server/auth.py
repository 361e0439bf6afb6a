"""Admin authentication: ``Authorization: Bearer <SOCIALDM_ADMIN_TOKEN>`` (401 missing, 403 wrong)."""

from __future__ import annotations

import hmac

from fastapi import Depends, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from server.errors import Forbidden, Unauthorized

# Declares the bearer scheme in the OpenAPI schema; the check itself is check_admin's.
bearer = HTTPBearer(auto_error=False, scheme_name="adminToken", description="SOCIALDM_ADMIN_TOKEN")


def check_admin(request: Request) -> None:
    """Raise 401 without a bearer token, 403 with a wrong one."""
    header = request.headers.get("authorization", "")
    scheme, _, token = header.partition(" ")
    if not header or scheme.lower() != "bearer" or not token.strip():
        raise Unauthorized("an admin bearer token is required", code="missing_token")
    expected = request.app.state.settings.admin_token or ""
    if not expected or not hmac.compare_digest(token.strip().encode(), expected.encode()):
        raise Forbidden("the admin token is wrong", code="wrong_token")


def require_admin(request: Request, _: HTTPAuthorizationCredentials | None = Depends(bearer)) -> None:
    """Dependency of every admin route."""
    check_admin(request)
