"""The heartbeats' own channel: UDP datagrams at the same port number as an agent's TCP address.

A lost datagram is lost, not resent, so the heartbeats that arrive say what the radio delivers.
Over TCP they would say when TCP stalls: one lost segment holds back all that follow it until its
retransmission, whose timeout doubles with each loss. What a datagram carries is sealed and opened
by the wire (:func:`bodyguards.field.wire.datagram`); this module only moves bytes.
"""

from __future__ import annotations

import socket
from typing import Dict, Mapping, Optional, Tuple


def host_port(address: str) -> Tuple[str, int]:
    """``tcp://host:port`` (``[v6]`` hosts too) as (host, port)."""
    rest = address[len("tcp://"):] if address.startswith("tcp://") else ""
    host, sep, port = rest.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ValueError(f"address: expected tcp://HOST:PORT, got {address!r}")
    return host.strip("[]"), int(port)


class Beacon:
    """A UDP socket bound at ``bound``'s host and port, sending to each peer's.

    Args:
        bound: this agent's bound TCP address (``tcp://IP:PORT``, as ZeroMQ reports it).
        peers: each peer's name and TCP address; hosts are resolved once, here.

    Raises:
        ValueError: the port cannot be bound or a peer's host does not resolve, naming which.
    """

    def __init__(self, bound: str, peers: Mapping[str, str]):
        host, port = host_port(bound)
        self._socket = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._socket.bind((host, port))
        except OSError as err:
            self._socket.close()
            raise ValueError(f"address: cannot bind the heartbeats' UDP port {host}:{port} ({err.strerror})") from None
        try:
            self._to: Dict[str, tuple] = {name: self._resolve(name, address) for name, address in peers.items()}
        except ValueError:
            self._socket.close()
            raise
        self._socket.setblocking(False)

    def _resolve(self, name: str, address: str) -> tuple:
        host, port = host_port(address)
        try:
            return socket.getaddrinfo(host, port, self._socket.family, socket.SOCK_DGRAM)[0][4]
        except OSError as err:
            raise ValueError(f"peers: {name}: cannot resolve {host!r} of {address!r} ({err})") from None

    def fileno(self) -> int:
        return self._socket.fileno()

    def send(self, peer: str, data: bytes) -> bool:
        """Sends ``data`` to ``peer``; False where the host refuses at once (no route, a local
        firewall, a full buffer): to the caller, as if the radio had lost it."""
        try:
            self._socket.sendto(data, self._to[peer])
        except OSError:
            return False
        return True

    def receive(self, max_bytes: int) -> Optional[bytes]:
        """The next datagram (cut at ``max_bytes + 1``, so an oversized one shows), or None."""
        try:
            return self._socket.recv(max_bytes + 1)
        except OSError:  # nothing after all, or an ICMP error for an earlier send
            return None

    def close(self) -> None:
        self._socket.close()
