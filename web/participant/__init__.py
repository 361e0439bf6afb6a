"""The participant chat page (static files shipped as package data)."""
