"""The test bed's hosts: one Linux network namespace per agent, as if each were its own computer.

Each agent's namespace has its own loopback (so its own ROS master at the usual
``127.0.0.1:11311``) and one radio interface, a veth link to a bridge in a hub namespace: the
shared air. The radio emulator (:mod:`bodyguards.field.radio`) decides on each host what
arrives; a token bucket (``tc tbf``) caps what each host sends. ``tc netem`` would add delay,
but not every kernel has it (this machine's answers "Specified qdisc kind is unknown"), so
:class:`Hosts` adds delay only when asked and the kernel can.

Everything made is removed on leaving the ``with`` block, also after a failure: every process
still in a namespace is killed first (a namespace lives on while a process holds it).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import time
from dataclasses import dataclass
from typing import Dict, List, Sequence

SUBNET = "10.231.9"  # the radio network: agent k at SUBNET.(k+1)/24
PREFIX = "bgtb"  # namespaces and links of the test bed start with this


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
    missing = [tool for tool in ("ip", "nft", "tc") if not shutil.which(tool)]
    if missing:
        return f"not installed: {', '.join(missing)} (tools/system_packages.sh)"
    probe = f"{PREFIX}probe{os.getpid()}"
    made = _ip("netns", "add", probe, check=False)
    if made.returncode != 0:
        return f"cannot make a network namespace here: {made.stderr.strip()}"
    _ip("netns", "del", probe, check=False)
    return ""


def qdisc_missing(kind: str) -> str:
    """Why this kernel cannot shape a link with ``tc`` qdisc ``kind`` (``tbf``, ``netem``); "" when it can.

    Tried on a veth link in a namespace of its own, removed afterwards.
    """
    probe = f"{PREFIX}q{os.getpid()}"
    args = {"tbf": ["rate", "1mbit", "burst", "16kb", "latency", "200ms"], "netem": ["delay", "1ms"]}[kind]
    try:
        _ip("netns", "add", probe)
        _ip("-n", probe, "link", "add", "d0", "type", "veth", "peer", "name", "d1")
        result = subprocess.run(["tc", "-n", probe, "qdisc", "add", "dev", "d0", "root", kind, *args],
                                capture_output=True, text=True)
        return "" if result.returncode == 0 else f"tc qdisc {kind}: {result.stderr.strip()}"
    except NetError as err:
        return str(err)
    finally:
        _ip("netns", "del", probe, check=False)


class Hosts:
    """The hosts of ``agents``, made on entering the ``with`` block and removed on leaving it.

    Args:
        agents: the agents, one host each (at most 250).
        rate_kbit: each host's sending capacity [kbit/s]; 0 for none.
        delay_ms: added to what each host sends [ms] (needs netem); 0 for none.
        tag: distinguishes this bed's names from another's on the same machine.
    """

    def __init__(self, agents: Sequence[str], rate_kbit: float = 0.0, delay_ms: float = 0.0, tag: str = ""):
        if not 1 <= len(agents) <= 250:
            raise ValueError(f"agents: 1 to 250, got {len(agents)}")
        if rate_kbit < 0 or delay_ms < 0:
            raise ValueError("rate_kbit, delay_ms: must be >= 0")
        tag = tag or str(os.getpid())
        self.hub = f"{PREFIX}hub{tag}"
        self.hosts: Dict[str, Host] = {
            agent: Host(agent, f"{PREFIX}{k}n{tag}", f"{PREFIX}{k}a{tag}"[:15], f"{SUBNET}.{k + 1}")
            for k, agent in enumerate(agents)}
        self._hub_ends = {agent: f"{PREFIX}{k}h{tag}"[:15] for k, agent in enumerate(agents)}
        self.rate_kbit, self.delay_ms = rate_kbit, delay_ms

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
        _ip("netns", "add", self.hub)
        _ip("-n", self.hub, "link", "add", "air", "type", "bridge")
        _ip("-n", self.hub, "link", "set", "air", "up")
        for agent, host in self.hosts.items():
            hub_end = self._hub_ends[agent]
            _ip("netns", "add", host.namespace)
            _ip("-n", host.namespace, "link", "set", "lo", "up")
            _ip("link", "add", host.device, "type", "veth", "peer", "name", hub_end)
            _ip("link", "set", host.device, "netns", host.namespace)
            _ip("link", "set", hub_end, "netns", self.hub)
            _ip("-n", self.hub, "link", "set", hub_end, "master", "air")
            _ip("-n", self.hub, "link", "set", hub_end, "up")
            _ip("-n", host.namespace, "addr", "add", f"{host.address}/24", "dev", host.device)
            _ip("-n", host.namespace, "link", "set", host.device, "up")
            self._shape(host)

    def _shape(self, host: Host) -> None:
        """The host's sending capacity and delay (``tc``); a kernel without netem refuses a delay."""
        if self.delay_ms > 0:
            qdisc = ["netem", "delay", f"{self.delay_ms:g}ms"]
            if self.rate_kbit > 0:
                qdisc += ["rate", f"{self.rate_kbit:g}kbit"]
        elif self.rate_kbit > 0:
            # burst: at least one full frame per tick; latency bounds the queue (no unbounded buffer)
            qdisc = ["tbf", "rate", f"{self.rate_kbit:g}kbit", "burst", "16kb", "latency", "200ms"]
        else:
            return
        result = subprocess.run(host.run("tc", "qdisc", "add", "dev", host.device, "root", *qdisc),
                                capture_output=True, text=True)
        if result.returncode != 0:
            raise NetError(f"tc qdisc {' '.join(qdisc)} on {host.agent}'s link: {result.stderr.strip()}")

    def remove(self) -> None:
        """Kills every process left in the bed's namespaces and removes them (with their links)."""
        names = [h.namespace for h in self.hosts.values()] + [self.hub]
        present = set(_ip("netns", "list", check=False).stdout.split())
        for ns in names:
            if ns in present:
                kill_all(ns)
        for ns in names:
            if ns in present:
                _ip("netns", "del", ns, check=False)

    def left_behind(self) -> List[str]:
        """The bed's namespaces that still exist (none after :meth:`remove`)."""
        names = {h.namespace for h in self.hosts.values()} | {self.hub}
        return sorted(ns for ns in _ip("netns", "list", check=False).stdout.split() if ns in names)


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
