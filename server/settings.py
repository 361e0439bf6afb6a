"""Server settings, read from ``SOCIALDM_*`` environment variables (pydantic-settings)."""

from __future__ import annotations

import secrets
from functools import lru_cache

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

DEFAULT_TOKENS = frozenset({"", "change-me", "changeme", "admin", "secret", "default"})


class SettingsError(RuntimeError):
    """Settings that the server refuses to start with."""


class Settings(BaseSettings):
    """Every server option. Outside dev mode a missing or default admin token is refused."""

    model_config = SettingsConfigDict(env_prefix="SOCIALDM_", extra="ignore")

    database_url: str = "sqlite:///./var/socialdm.sqlite3"
    admin_token: str | None = None
    dev: bool = False
    trial: str | None = Field(default=None, description="trial config path (TOML or YAML); default: the demo trial")
    max_text_chars: int = 500
    max_nbest: int = 10
    max_body_bytes: int = 64 * 1024
    rate_limit_per_minute: int = Field(default=120, ge=0,
                                       description="requests a minute on one session; 0 turns every rate limit off")
    sessions_per_ip_per_minute: int = Field(default=600, ge=0,
                                            description="sessions one client IP may start a minute; 0: no limit")
    sessions_per_participant_per_minute: int = Field(default=6, ge=0,
                                                     description="sessions one participant_id may start a minute")
    metrics_public: bool = Field(default=False, description="serve /metrics without the admin token")
    idle_timeout_s: int | None = Field(default=None, description="overrides the trial's idle timeout")
    sweep_interval_s: float = 30.0
    checkpoint_every: int = 200
    sqlite_busy_timeout_ms: int = 30000
    keep_alive_s: int = Field(default=75, ge=1,
                              description="seconds an idle HTTP keep-alive connection stays open: longer than a "
                                          "participant's pause between turns, so that no request meets a connection "
                                          "the server is closing (uvicorn's own default is 5)")
    service_threads: int = Field(default=4, ge=1, le=256,
                                 description="threads running participant requests (the work holds the GIL: few)")

    def check(self) -> None:
        """Raise SettingsError if the server must not start with these settings."""
        if not self.dev and (self.admin_token is None or self.admin_token.strip().lower() in DEFAULT_TOKENS):
            raise SettingsError("SOCIALDM_ADMIN_TOKEN is missing or a default value; set a secret token "
                                "(or SOCIALDM_DEV=1 for development)")

    def with_dev_token(self) -> "Settings":
        """In dev mode, a random admin token when none is set."""
        if self.dev and not self.admin_token:
            return self.model_copy(update={"admin_token": secrets.token_urlsafe(18)})
        return self


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """The process's settings (read once)."""
    return Settings()
