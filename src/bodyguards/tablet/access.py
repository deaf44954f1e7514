"""Who may open the tablet: where it listens, and the shared key it asks for off localhost."""

from __future__ import annotations

import hmac
import ipaddress
import os
from dataclasses import dataclass
from typing import Optional, Tuple

DEFAULT_HOST = "127.0.0.1"  # `--serve PORT` listens here: the operator's own machine only
KEY_ENV = "BODYGUARDS_TABLET_KEY"  # the mission's shared key, read from the environment (not argv: ps shows argv)


def parse_address(text: str) -> Tuple[str, int]:
    """``[HOST:]PORT`` -> (host, port); host defaults to :data:`DEFAULT_HOST`, ``[::1]:PORT`` for IPv6.

    Raises:
        ValueError: no port, a port outside 0..65535 (0: any free port), or an empty host.
    """
    host, sep, port = text.rpartition(":")
    if not sep:
        host = DEFAULT_HOST
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    if sep and not host:
        raise ValueError(f"expected [HOST:]PORT, got {text!r} (empty host)")
    try:
        number = int(port)
    except ValueError:
        raise ValueError(f"expected [HOST:]PORT with a whole-number PORT, got {text!r}") from None
    if not 0 <= number <= 65535:
        raise ValueError(f"port must be in 0..65535, got {number}")
    return host, number


def is_loopback(host: str) -> bool:
    """Whether ``host`` is this machine only (localhost, 127.0.0.0/8, ::1)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class Access:
    """The access rule: open on loopback without a key; a key, when there is one, is always required.

    Attributes:
        host: the address listened on.
        key: the shared key, or None.
    """

    host: str
    key: Optional[str] = None

    def __post_init__(self) -> None:
        if self.key is not None and not self.key:
            raise ValueError(f"{KEY_ENV}: the shared key is empty")
        if self.key is None and not is_loopback(self.host):
            raise ValueError(f"the tablet on {self.host} (not localhost) needs the mission's shared key: "
                             f"set {KEY_ENV}, and open the page with ?key=...")

    @classmethod
    def from_environment(cls, host: str) -> Access:
        """The rule for ``host`` with the key from :data:`KEY_ENV`, if set."""
        key = os.environ.get(KEY_ENV)
        return cls(host, key if key is not None else None)

    def allows(self, token: Optional[str]) -> bool:
        """Whether a request carrying ``token`` (the URL's ``key``) may in; compared in constant time."""
        if self.key is None:
            return True
        if token is None:
            return False
        return hmac.compare_digest(token.encode("utf-8", "surrogateescape"), self.key.encode("utf-8"))
