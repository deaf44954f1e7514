"""The test bed's hosts: one Linux network namespace per agent, as if each were its own computer.

Each agent's namespace has its own loopback (so its own ROS master at the usual
``127.0.0.1:11311``) and one radio interface on ``SUBNET``: a TAP device whose other end is the
air (:mod:`bodyguards.field.air`, in the referee's process), which delays every frame and caps
what each host sends. The radio emulator (:mod:`bodyguards.field.radio`) decides on each host
what arrives at all.

Everything made is removed on leaving the ``with`` block, also after a failure: every process
still in a namespace is killed first (a namespace lives on while a process holds it), then the
air stops (its TAP devices go with it), then the namespaces go.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import subprocess
import time
from dataclasses import dataclass
from typing import Dict, List, Sequence

from bodyguards.field.air import Air, open_tap

SUBNET = "10.231.9"  # the radio network: agent k at SUBNET.(k+1)/24
PREFIX = "bgtb"  # namespaces and devices of the test bed start with this


class NetError(RuntimeError):
    """A test bed that cannot be made here, with the reason."""


@dataclass(frozen=True)
class Host:
    """One agent's host: its namespace, its radio interface and address."""

    agent: str
    namespace: str
    device: str
    address: str

    def run(self, *argv: str) -> List[str]:
        """The command line that runs ``argv`` on this host."""
        return ["ip", "netns", "exec", self.namespace, *argv]


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    result = subprocess.run(["ip", *args], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise NetError(f"ip {' '.join(args)}: {result.stderr.strip()}")
    return result


def unavailable() -> str:
    """Why the test bed cannot be made here ("" when it can)."""
    if os.geteuid() != 0:
        return "needs root to make network namespaces"
    missing = [tool for tool in ("ip", "nft", "roslaunch") if not shutil.which(tool)]
    if missing:
        return f"not installed or not on PATH: {', '.join(missing)} (tools/system_packages.sh; source the devel space)"
    probe = f"{PREFIX}probe{os.getpid()}"
    made = _ip("netns", "add", probe, check=False)
    if made.returncode != 0:
        return f"cannot make a network namespace here: {made.stderr.strip()}"
    _ip("netns", "del", probe, check=False)
    try:
        os.close(open_tap(probe[:15]))
    except OSError as err:
        return f"cannot make a TAP device (/dev/net/tun): {err.strerror}"
    return ""


class Hosts:
    """The hosts of ``agents`` on ``air``, made on entering the ``with`` block and removed on leaving it.

    Args:
        agents: the agents, one host each (at most 250).
        air: the medium between them (started here, stopped on leaving).
        tag: distinguishes this bed's names from another's on the same machine.
    """

    def __init__(self, agents: Sequence[str], air: Air, tag: str = ""):
        if not 1 <= len(agents) <= 250:
            raise ValueError(f"agents: 1 to 250, got {len(agents)}")
        tag = tag or str(os.getpid())
        self.air = air
        self.hosts: Dict[str, Host] = {
            agent: Host(agent, f"{PREFIX}{k}n{tag}", f"{PREFIX}{k}r{tag}"[:15], f"{SUBNET}.{k + 1}")
            for k, agent in enumerate(agents)}

    def __enter__(self) -> Hosts:
        try:
            self._make()
        except BaseException:
            self.remove()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.remove()

    def _make(self) -> None:
        for agent, host in self.hosts.items():
            _ip("netns", "add", host.namespace)
            _ip("-n", host.namespace, "link", "set", "lo", "up")
            try:
                self.air.attach(agent, host.device)
            except OSError as err:
                raise NetError(f"{agent}'s radio interface {host.device}: {err.strerror}") from None
            _ip("link", "set", host.device, "netns", host.namespace)
            _ip("-n", host.namespace, "addr", "add", f"{host.address}/24", "dev", host.device)
            _ip("-n", host.namespace, "link", "set", host.device, "up")
        self.air.start()

    def remove(self) -> None:
        """Kills every process left in the bed's namespaces, stops the air (its TAP devices go),
        and removes the namespaces."""
        names = [h.namespace for h in self.hosts.values()]
        present = set(_ip("netns", "list", check=False).stdout.split())
        for ns in names:
            if ns in present:
                kill_all(ns)
        self.air.stop()
        for ns in names:
            if ns in present:
                _ip("netns", "del", ns, check=False)


def remove_orphans() -> List[str]:
    """Removes the namespaces (and their processes) of test beds whose referee is gone (killed
    with SIGKILL, say, before it could clean up); returns their names."""
    pattern = re.compile(rf"^{PREFIX}\d+n(\d+)$")
    removed = []
    for ns in _ip("netns", "list", check=False).stdout.split():
        match = pattern.match(ns)
        if match and not os.path.exists(f"/proc/{match.group(1)}"):
            kill_all(ns)
            _ip("netns", "del", ns, check=False)
            removed.append(ns)
    return removed


def kill_all(namespace: str, grace_s: float = 3.0, signals=(signal.SIGTERM, signal.SIGKILL)) -> None:
    """Each of ``signals`` in turn to every process in ``namespace``, ``grace_s`` apart until none is left."""
    for sig in signals:
        pids = [int(p) for p in _ip("netns", "pids", namespace, check=False).stdout.split()]
        for pid in pids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, sig)
        deadline = time.monotonic() + grace_s
        while pids and time.monotonic() < deadline:
            if not _ip("netns", "pids", namespace, check=False).stdout.split():
                return
            time.sleep(0.1)
