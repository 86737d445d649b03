"""Access: the console's token, and the Host and Origin checks.

Every route but ``/api/health`` and every WebSocket needs the token — ``Authorization: Bearer``,
``?token=`` (WebSockets and the dashboard's first load) or the ``spar_token`` cookie the
dashboard keeps. Host must be one the console answers to (a DNS-rebinding guard); a browser's
Origin, when sent, must be the console's own.
"""

from __future__ import annotations

import hmac
import ipaddress
import secrets
from collections.abc import Mapping

__all__ = ["COOKIE", "AccessPolicy", "is_loopback", "new_token"]

COOKIE = "spar_token"


def new_token() -> str:
    """A fresh random access token (128 bits, URL-safe)."""
    return secrets.token_urlsafe(16)


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


class AccessPolicy:
    """Decides whether a request (its headers, query and cookies) may go through.

    Host and Origin are compared by host name (any port): what they guard against is another
    site's name resolving to this machine (DNS rebinding) or another site's page calling in.
    """

    def __init__(self, *, token: str, host: str) -> None:
        self.token = token
        names = {host.strip("[]")}
        if is_loopback(host) or host in ("0.0.0.0", "::"):
            names |= {"127.0.0.1", "localhost", "::1"}
        self.names = frozenset(names)

    @staticmethod
    def _name(authority: str) -> str:
        if authority.startswith("["):
            return authority[1:].split("]", 1)[0]
        return authority.rsplit(":", 1)[0] if authority.count(":") == 1 else authority

    def host_allowed(self, host_header: str | None) -> bool:
        return host_header is not None and self._name(host_header) in self.names

    def origin_allowed(self, origin_header: str | None) -> bool:
        if origin_header is None:
            return True
        scheme, _, authority = origin_header.partition("://")
        return scheme in ("http", "https") and self._name(authority) in self.names

    def token_ok(
        self,
        headers: Mapping[str, str],
        query: Mapping[str, str],
        cookies: Mapping[str, str],
    ) -> bool:
        offered = []
        auth = headers.get("authorization", "")
        if auth.lower().startswith("bearer "):
            offered.append(auth[7:].strip())
        if "token" in query:
            offered.append(query["token"])
        if COOKIE in cookies:
            offered.append(cookies[COOKIE])
        return any(hmac.compare_digest(t.encode(), self.token.encode()) for t in offered)
