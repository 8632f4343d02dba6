"""Domains: each one a plugin registered through the public plugin API."""

__all__: list[str] = []
