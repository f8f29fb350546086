"""Who may use the web server: loopback is open, any other address needs the server's token.

A server bound beyond this machine (`serve --host 0.0.0.0`, for a tablet) has a token (`--token`, or one made
at start and printed once in the address). A client shows it once, as a header (`Authorization: Bearer T` or
`X-Objsearch-Token: T`) or in the first URL (`/?token=T`, which answers with a cookie and the same address
without it, so the token leaves the address bar and the history); the cookie carries it from then on. Without
it every route (the page, missions, run files, event streams) answers 401. Whatever the address, a request that
changes state (POST, PUT, PATCH, DELETE) from a browser page of another origin is refused (403): a page
elsewhere cannot start missions on a server that trusts loopback.
"""
from __future__ import annotations

import hmac
import ipaddress
import secrets
from dataclasses import dataclass
from http.cookies import SimpleCookie
from urllib.parse import urlencode, urlsplit

from starlette.datastructures import Headers, QueryParams
from starlette.responses import JSONResponse, RedirectResponse, Response
from starlette.types import ASGIApp, Receive, Scope, Send

TOKEN_COOKIE = "objsearch_token"
TOKEN_HEADER = "x-objsearch-token"
TOKEN_QUERY = "token"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
TOKEN_BYTES = 24  # 192 random bits, URL-safe base64


def new_token() -> str:
    return secrets.token_urlsafe(TOKEN_BYTES)


def is_loopback(host: str) -> bool:
    """Whether a bound address (an IP literal, as a socket reports it) is reachable from this machine only."""
    try:
        return ipaddress.ip_address(host.strip("[]").split("%")[0]).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class AccessPolicy:
    """The token a client must show; None: open (a loopback server)."""

    token: str | None = None

    def accepts(self, shown: str | None) -> bool:
        if self.token is None:
            return True
        return shown is not None and hmac.compare_digest(shown.encode(), self.token.encode())


def _shown_token(headers: Headers) -> str | None:
    """The token a request carries in a header or its cookie, if any."""
    authorization = headers.get("authorization", "")
    scheme, _, credentials = authorization.partition(" ")
    if scheme.lower() == "bearer" and credentials.strip():
        return credentials.strip()
    if headers.get(TOKEN_HEADER):
        return headers[TOKEN_HEADER]
    cookie = SimpleCookie()
    try:
        cookie.load(headers.get("cookie", ""))
    except Exception:  # noqa: BLE001 - a malformed cookie header carries no token
        return None
    morsel = cookie.get(TOKEN_COOKIE)
    return morsel.value if morsel is not None else None


def _same_origin(headers: Headers, scheme: str) -> bool:
    """No Origin header (not a browser page), or one naming this server as the client reached it (Host)."""
    origin = headers.get("origin")
    if origin is None:
        return True
    parts = urlsplit(origin)
    return parts.scheme == scheme and parts.netloc.lower() == headers.get("host", "").lower()


def _refusal(status: int, message: str) -> Response:
    return JSONResponse({"error": message, "field": None}, status_code=status)


class AccessControl:
    """ASGI middleware applying an AccessPolicy to every HTTP request (lifespan passes through)."""

    def __init__(self, app: ASGIApp, policy: AccessPolicy):
        self.app, self.policy = app, policy

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        response = self.refusal(scope)
        if response is None:
            await self.app(scope, receive, send)
        else:
            await response(scope, receive, send)

    def refusal(self, scope: Scope) -> Response | None:
        """The answer instead of the application's, or None to let the request through."""
        headers = Headers(scope=scope)
        if scope["method"] not in SAFE_METHODS and not _same_origin(headers, scope.get("scheme", "http")):
            return _refusal(403, f"a request from {headers['origin']} may not change this server's state")
        if self.policy.accepts(_shown_token(headers)):
            return None
        query = QueryParams(scope.get("query_string", b""))
        query_token = query.get(TOKEN_QUERY)
        if scope["method"] in SAFE_METHODS and self.policy.accepts(query_token):
            return self._keep_in_cookie(scope, query, query_token)
        return _refusal(401, "this server needs its token: open the address it printed at start "
                             "(…/?token=…), or send the header 'Authorization: Bearer TOKEN'")

    @staticmethod
    def _keep_in_cookie(scope: Scope, query: QueryParams, token: str | None) -> Response:
        """The same address without the token, with the token in an HttpOnly cookie for this server (and the
        token out of the request, so that the server's access log does not print it again)."""
        rest = urlencode([(key, value) for key, value in query.multi_items() if key != TOKEN_QUERY])
        scope["query_string"] = rest.encode()
        response = RedirectResponse(scope["path"] + (f"?{rest}" if rest else ""), status_code=303)
        response.set_cookie(TOKEN_COOKIE, token or "", httponly=True, samesite="lax", path="/")
        return response
