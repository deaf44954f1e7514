"""The test bed's control channel: what is not the radio.

Each agent's simulated platform (sim_node hosting that one agent, on the agent's own master in
its own network namespace) tells the mission's referee where the agent truly is, and the
referee tells every platform when the mission has ended. Only the referee and its radio
emulator gather the true positions; the agents' hosts see each other only over the radio.

The channel is Unix datagram sockets in one directory that the referee makes and only its
user may enter (mode 0700): a socket file is reachable from every network namespace of the
machine (they share the file system) and from no other machine, and the directory's mode is
who may talk on it. Each message is one JSON object in one datagram (at most
:data:`MAX_BYTES`), read and checked by :func:`parse` before anything uses it: a malformed one
is an error with the reason, never a crash, and nothing in it is run.
"""

from __future__ import annotations

import errno
import json
import math
import os
import socket
from dataclasses import dataclass
from pathlib import Path
from typing import Collection, List, Optional, Tuple

MAX_BYTES = 512
REFEREE = "referee"  # the referee's socket name in the directory
KINDS = ("pose", "end")


class ControlError(ValueError):
    """A control message that cannot be used, with the reason."""


@dataclass(frozen=True)
class Report:
    """One control message.

    Attributes:
        kind: ``pose`` (an agent's true position at mission time ``t``) or ``end`` (the mission
            ended with ``status``: from the operator's platform to the referee, and from the
            referee to every platform).
        agent: who it is about (the sender's agent, or the referee).
        t: mission time [s].
        position: ``pose``: the true position [m, world].
        status: ``end``: the mission's status (``reached``, ``timeout``, ...).
    """

    kind: str
    agent: str
    t: float
    position: Tuple[float, float] = (0.0, 0.0)
    status: str = ""

    def encode(self) -> bytes:
        """The datagram of this report."""
        body = {"kind": self.kind, "agent": self.agent, "t": self.t}
        if self.kind == "pose":
            body["x"], body["y"] = self.position
        else:
            body["status"] = self.status
        data = json.dumps(body, separators=(",", ":")).encode()
        if len(data) > MAX_BYTES:
            raise ControlError(f"report of {len(data)} bytes is over {MAX_BYTES}")
        return data


def parse(data: bytes, agents: Collection[str]) -> Report:
    """The report in datagram ``data`` from one of ``agents`` (or the referee).

    Raises:
        ControlError: too long, not a JSON object, an unknown kind or agent, a field missing or
            of the wrong type, a number not finite.
    """
    if len(data) > MAX_BYTES:
        raise ControlError(f"{len(data)} bytes, over {MAX_BYTES}")
    try:
        body = json.loads(data.decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ControlError(f"not JSON: {err}") from None
    if not isinstance(body, dict):
        raise ControlError("not a JSON object")
    kind, agent = body.get("kind"), body.get("agent")
    if kind not in KINDS:
        raise ControlError(f"kind: expected one of {', '.join(KINDS)}, got {kind!r}")
    if agent != REFEREE and agent not in agents:
        raise ControlError(f"agent: {agent!r} is not of this mission")
    t = _number(body, "t")
    if kind == "pose":
        return Report(kind, agent, t, (_number(body, "x"), _number(body, "y")))
    status = body.get("status")
    if not isinstance(status, str) or not status or len(status) > 32:
        raise ControlError(f"status: expected a short string, got {status!r}")
    return Report(kind, agent, t, status=status)


def _number(body: dict, name: str) -> float:
    value = body.get(name)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ControlError(f"{name}: expected a finite number, got {value!r}")
    return float(value)


def make_directory(path: Path) -> Path:
    """The channel's directory, made for this user only (mode 0700)."""
    path.mkdir(mode=0o700, parents=True, exist_ok=True)
    os.chmod(path, 0o700)
    return path


class ControlSocket:
    """One end of the channel: a Unix datagram socket named ``name`` in ``directory``.

    Args:
        directory: the channel's directory (:func:`make_directory`).
        name: this end's name (an agent, or :data:`REFEREE`).
    """

    def __init__(self, directory: Path, name: str):
        self.directory = Path(directory)
        self.path = self.directory / f"{name}.sock"
        if self.path.exists():
            self.path.unlink()  # left by an earlier run of the same end (a restarted platform)
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        try:
            self.sock.bind(str(self.path))
        except OSError as err:
            self.sock.close()
            raise ControlError(f"{self.path}: cannot bind: {err.strerror}") from None
        self.sock.setblocking(False)

    def send(self, to: str, report: Report) -> bool:
        """Sends ``report`` to the end called ``to``; False if that end is not there (yet, or any more)."""
        try:
            self.sock.sendto(report.encode(), str(self.directory / f"{to}.sock"))
            return True
        except OSError as err:
            if err.errno in (errno.ENOENT, errno.ECONNREFUSED, errno.EAGAIN):
                return False
            raise

    def receive(self, agents: Collection[str]) -> Tuple[List[Report], List[str]]:
        """Every datagram waiting: the reports, and why each refused one was refused."""
        reports: List[Report] = []
        refused: List[str] = []
        while True:
            try:
                data = self.sock.recv(MAX_BYTES + 1)
            except (BlockingIOError, InterruptedError):
                return reports, refused
            try:
                reports.append(parse(data, agents))
            except ControlError as err:
                refused.append(str(err))

    def close(self, unlink: bool = True) -> None:
        """Closes the socket (and removes its file)."""
        self.sock.close()
        if unlink and self.path.exists():
            self.path.unlink()


def wait_readable(sock: ControlSocket, timeout: Optional[float]) -> None:
    """Blocks until a datagram waits on ``sock`` or ``timeout`` [s] passes."""
    import select

    select.select([sock.sock], [], [], timeout)
