"""Domains: ontology, venue database and value matching."""

from dm_core.domain.database import DONTCARE, VenueDB
from dm_core.domain.loader import DomainError, load_domain, load_pydial, shipped_domains
from dm_core.domain.ontology import Domain

__all__ = ["DONTCARE", "Domain", "DomainError", "VenueDB", "load_domain", "load_pydial", "shipped_domains"]
