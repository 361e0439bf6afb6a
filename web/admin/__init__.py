"""The admin dashboard (static files shipped as package data)."""
