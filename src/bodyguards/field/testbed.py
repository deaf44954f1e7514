"""A whole mission on the field test bed: every agent on its own ROS master in its own network
namespace, packets only through the field links over an emulated radio (``bodyguards testbed``).

The referee (this process, in the machine's own namespace) makes the hosts
(:mod:`bodyguards.field.testbed_net`) on the air between them (:mod:`bodyguards.field.air`,
a thread of this process: the delay and each host's sending rate), starts ``launch/testbed_agent.launch`` on each (its
master, its simulated platform, its robot or operator node, its field link), and then only
listens on the control channel (:mod:`bodyguards.field.control`): from the true positions the
platforms report it opens and closes each pair's link by ``eq:com`` on the ground truth, with
random loss on the links that hold (:mod:`bodyguards.field.radio`). When the operator's
platform reports the end (the operator at the goal, or time out), it tells every platform,
waits for the launches to finish, and merges the hosts' ``summary.json``: the mission's
figures from the operator's host (reach time, safety, the operator's walk), each robot's from
its own, the radio's and the links' counts. The hosts are removed afterwards, also on a failure.
"""

from __future__ import annotations

import json
import math
import os
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from bodyguards.agent.names import OPERATOR, is_agent
from bodyguards.field import control
from bodyguards.field.air import Air
from bodyguards.field.radio import NftRadio
from bodyguards.field.testbed_net import Hosts, kill_all, remove_orphans, unavailable

PORT = 7400  # every field link listens here, on its host's radio address


@dataclass(frozen=True)
class TestbedConfig:
    """A test bed mission.

    Attributes:
        mission: a mission name in ``worlds/`` or a mission YAML.
        robots: team size (0: the mission's).
        seed: as ``bodyguards run --seed``.
        method: the agents' strategy.
        rate: simulated seconds per wall-clock second, on every host.
        loss: share of packets lost on a link that holds, in [0, 1).
        rate_kbit: each host's sending capacity [kbit/s]; 0 for none.
        delay_ms: every frame's one-way delay on the air [ms].
        startup_s: [s] of wall time for the hosts to start before mission time 0.
        out: where the merged ``summary.json`` and each host's folder go.
        restart: ``ROBOT@T``: at mission time T [s] every process on that robot's host is
            killed (SIGKILL: its master, platform, nodes and link at once, as a power cut),
            and after ``down_s`` [s] of wall time its launch starts again, the platform where the
            base had stopped; "" for none.
        down_s: how long the restarted host stays dead [s].
    """

    mission: str = "tiny_rooms"
    robots: int = 0
    seed: int = 0
    method: str = "bodyguards"
    rate: float = 1.0
    loss: float = 0.2
    rate_kbit: float = 1000.0
    delay_ms: float = 50.0
    startup_s: float = 20.0
    out: str = "results/testbed"
    restart: str = ""
    down_s: float = 5.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.loss < 1.0:
            raise ValueError(f"loss: must be in [0, 1), got {self.loss}")
        if not self.rate > 0 or min(self.startup_s, self.robots, self.rate_kbit, self.delay_ms) < 0:
            raise ValueError("rate: must be > 0; startup_s, robots, rate_kbit, delay_ms: >= 0")
        self.restart_at()

    def restart_at(self) -> Optional[Tuple[str, float]]:
        """``restart`` as (robot, mission time [s]), or None.

        Raises:
            ValueError: not ``robot_<i>@T`` with T > 0.
        """
        if not self.restart:
            return None
        name, _, when = self.restart.partition("@")
        try:
            t = float(when)
        except ValueError:
            t = math.nan
        if not (is_agent(name) and name != OPERATOR and t > 0 and math.isfinite(t)):
            raise ValueError(f"restart: expected ROBOT@T (robot_<i>, T > 0 [s]), got {self.restart!r}")
        return name, t


def _worlds() -> Path:
    return Path(__file__).resolve().parents[3] / "worlds"


def _simulation(cfg: TestbedConfig):
    """The mission as every platform builds it (the same seed: the same starts and adversaries)."""
    from bodyguards.graph import briefing
    from bodyguards.graph.sim_world import PlannedElsewhere
    from bodyguards.sim.runner import build_simulation
    from bodyguards.world.mission import load_mission

    path = briefing.resolve_mission(cfg.mission, _worlds())
    return path, build_simulation(load_mission(path), PlannedElsewhere(cfg.method), seed=cfg.seed,
                                  robots=cfg.robots or None)


@dataclass(frozen=True)
class _Bed:
    """What every host's launch is given: the hosts, the peers' file, the control channel's
    directory, mission time 0 on the wall clock, the mission's shared key."""

    hosts: Hosts
    peers: Path
    channel: Path
    start_wall: float
    key: str


class Referee:
    """The test bed's referee and radio emulator for one mission (see the module's text)."""

    def __init__(self, cfg: TestbedConfig):
        from bodyguards.strategy.registry import METHODS

        if cfg.method not in METHODS:
            raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {cfg.method!r}")
        self.cfg = cfg
        self.path, sim = _simulation(cfg)
        self.sim = sim
        self.agents = [r.view.name for r in sim.robots] + [OPERATOR]
        self.starts = {a.view.name: a.view.position for a in [*sim.robots, sim.operator]}
        self.positions = dict(self.starts)
        self.out = Path(cfg.out)
        self.refused: List[str] = []
        self.log: List[str] = []
        self.t = 0.0  # the latest mission time reported
        restart = cfg.restart_at()
        if restart is not None and restart[0] not in self.agents:
            raise ValueError(f"restart: {restart[0]} is not of this team ({', '.join(self.agents)})")
        self._restart = restart
        self._down: Optional[Tuple[float, float]] = None  # (wall time it went down, mission time then)
        self._bed: Optional[_Bed] = None  # set when the hosts are up

    def run(self) -> dict:
        """Runs the mission; returns the merged summary (also written to ``out/summary.json``)."""
        reason = unavailable()
        if reason:
            raise RuntimeError(f"the test bed cannot run here: {reason}")
        self.out.mkdir(parents=True, exist_ok=True)
        channel = control.make_directory(Path(tempfile.mkdtemp(prefix="bg_control_")))
        try:
            air = Air(delay_s=self.cfg.delay_ms / 1000.0, rate_bps=self.cfg.rate_kbit * 1000.0)
            with Hosts(self.agents, air) as hosts:
                return self._run_on(hosts, channel)
        finally:
            shutil.rmtree(channel, ignore_errors=True)

    def _run_on(self, hosts: Hosts, channel: Path) -> dict:
        cfg = self.cfg
        radio = NftRadio({a: (h.namespace, h.address) for a, h in hosts.hosts.items()}, self.sim.truth,
                         self.sim.params.comm_range, cfg.loss)
        (self.out / "radio.jsonl").unlink(missing_ok=True)
        radio.update(self.positions)
        self._log_radio(radio)
        peers = self.out / "peers.yaml"
        peers.write_text("".join(f"{a}: tcp://{h.address}:{PORT}\n" for a, h in hosts.hosts.items()))
        referee = control.ControlSocket(channel, control.REFEREE)
        start_wall = time.time() + cfg.startup_s
        self._bed = _Bed(hosts, peers, channel, start_wall, secrets.token_hex(16))  # the mission's shared key
        launches = {a: self._launch(a) for a in self.agents}
        wall_limit = start_wall + self.sim.config.time_limit / cfg.rate + 30.0
        status = None
        try:
            while status is None:
                control.wait_readable(referee, 0.2)
                status = self._take(referee, radio)
                down = self._power_cycle(launches)
                gone = [a for a, p in launches.items() if p.poll() is not None and a != down]
                if status is None and gone:
                    status = "host_exited"
                    self.log.append(f"{', '.join(gone)}'s launch ended before the mission did")
                if status is None and time.time() > wall_limit:
                    status = "timeout"
            for agent in self.agents:
                referee.send(agent, control.Report("end", control.REFEREE, 0.0, status=status))
            self._stop(launches)
        finally:
            for process in launches.values():
                if process.poll() is None:
                    process.kill()
            referee.close()
        return self._summary(status, radio, hosts.air)

    def _power_cycle(self, launches: Dict[str, subprocess.Popen]) -> Optional[str]:
        """``restart``: cuts the robot's host at its time, starts it again ``down_s`` later.
        Returns the robot while its host is down (its launch has ended: no failure)."""
        if self._restart is None:
            return None
        agent, at = self._restart
        if self._down is None and self.t >= at:
            kill_all(self._bed.hosts.hosts[agent].namespace, grace_s=2.0, signals=(signal.SIGKILL,))
            self._down = (time.monotonic(), self.t)
            self.log.append(f"{agent}: host killed at {self.t:.1f} s at {self.positions[agent]}")
        if self._down is None:
            return None
        went, t = self._down
        if launches[agent].poll() is not None and time.monotonic() - went >= self.cfg.down_s:
            x, y = self.positions[agent]
            launches[agent] = self._launch(agent, (t, x, y))
            self.log.append(f"{agent}: host started again at {self.t:.1f} s, where it had stopped")
            self._restart = None
            return None
        return agent

    def _launch(self, agent: str, resume: Tuple[float, ...] = ()) -> subprocess.Popen:
        """Starts ``agent``'s launch on its host (``resume``: its platform's ``~resume``)."""
        cfg, bed = self.cfg, self._bed
        host = bed.hosts.hosts[agent]
        folder = self.out / agent
        folder.mkdir(parents=True, exist_ok=True)
        x, y = self.starts[agent]
        env = {**os.environ, "ROS_MASTER_URI": "http://127.0.0.1:11311", "ROS_HOSTNAME": "127.0.0.1",
               "ROS_HOME": str(folder / "ros"), "ROS_LOG_DIR": str(folder / "ros" / "log"),
               "BODYGUARDS_LINK_KEY": bed.key}
        env.pop("ROS_IP", None)
        args = [f"agent:={agent}", f"mission:={self.path}", f"robots:={len(self.agents) - 1}", f"seed:={cfg.seed}",
                f"method:={cfg.method}", f"rate:={cfg.rate:g}", f"out:={folder}", f"peers:={bed.peers}",
                f"x:={x!r}", f"y:={y!r}", f"control_dir:={bed.channel}", f"start_wall:={bed.start_wall!r}",
                f"resume:=[{', '.join(repr(v) for v in resume)}]"]
        with open(folder / "launch.log", "a") as log:  # the child keeps its own copy of the descriptor
            return subprocess.Popen(host.run("roslaunch", "bodyguards", "testbed_agent.launch", *args), env=env,
                                    stdout=log, stderr=subprocess.STDOUT, start_new_session=True)

    def _take(self, referee: control.ControlSocket, radio: NftRadio) -> Optional[str]:
        """The platforms' reports: positions to the radio; the operator's end, if it came."""
        reports, refused = referee.receive(self.agents)
        self.refused += refused
        status = None
        for report in reports:
            if report.kind == "pose":
                self.positions[report.agent] = report.position
                self.t = max(self.t, report.t)
            elif report.agent == OPERATOR:
                status = report.status
        if radio.update(self.positions):
            self._log_radio(radio)
        return status

    def _log_radio(self, radio: NftRadio) -> None:
        """One line of ``out/radio.jsonl``: when the links changed, where everyone was, which pairs were cut."""
        line = {"t": self.t, "positions": {a: list(p) for a, p in sorted(self.positions.items())},
                "cut": sorted(sorted(pair) for pair in radio.blocked)}
        with open(self.out / "radio.jsonl", "a") as log:
            log.write(json.dumps(line) + "\n")

    def _stop(self, launches: Dict[str, subprocess.Popen], grace_s: float = 30.0) -> None:
        """Waits for each launch to end by itself (its sim_node ends it), then SIGINT, then SIGKILL."""
        deadline = time.monotonic() + grace_s
        for process in launches.values():
            try:
                process.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGINT)
        for process in launches.values():
            try:
                process.wait(timeout=15.0)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)

    def _summary(self, status: str, radio: NftRadio, air: Air) -> dict:
        """The hosts' summaries merged (see the module's text), written to ``out/summary.json``."""
        hosts = {a: _read_json(self.out / a / "summary.json") for a in self.agents}
        links = {a: _read_json(self.out / a / "link_counts.json") for a in self.agents}
        result = dict(hosts[OPERATOR] or {})
        result["status"] = status
        robots = [name for name in self.agents if name != OPERATOR]
        result["robot_distance_m"] = [((hosts[r] or {}).get("robot_distance_m") or [0.0] * len(robots))[k]
                                      for k, r in enumerate(robots)]
        finds = [(hosts[r] or {}).get("find_time_s") for r in robots]
        result["find_time_s"] = min((f for f in finds if f is not None), default=None)
        # Each host times its own planner: the robots' cycles are on the robots' hosts.
        result["planning_ms"] = {a: (s or {}).get("planning_ms", {}) for a, s in hosts.items()}
        cells = self.sim.truth.width * self.sim.truth.height
        result["testbed"] = {
            "config": asdict(self.cfg),
            "hosts_reported": sorted(a for a, s in hosts.items() if s is not None),
            "radio_link_changes": radio.changes,
            "air": {"frames": dict(air.counts.frames), "bytes": dict(air.counts.bytes),
                    "dropped_full_queue": dict(air.counts.dropped_full)},
            "link_rtt_s": {a: (c or {}).get("rtt_s", {}) for a, c in links.items()},
            "control_refused": self.refused,
            "log": self.log,
            "link_bytes_sent": {a: sum((c or {}).get("bytes_sent", {}).values()) for a, c in links.items()},
            "link_bytes_sent_by_kind": {a: (c or {}).get("bytes_sent", {}) for a, c in links.items()},
            "link_frames_sent": {a: (c or {}).get("frames_sent", {}) for a, c in links.items()},
            # What the same map frames would have cost as whole raw maps (cells and cleared mask, a byte each)
            "whole_map_bytes": {a: 2 * cells * (c or {}).get("frames_sent", {}).get("map", 0)
                                for a, c in links.items()},
            "link_refused": {a: (c or {}).get("rejected", {}) for a, c in links.items()},
            "maps_given_up": {a: (c or {}).get("maps_given_up", 0) for a, c in links.items()},
        }
        (self.out / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
        return result


def _read_json(path: Path) -> Optional[dict]:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def main(argv: Optional[List[str]] = None) -> int:
    """``bodyguards testbed``: one mission on the test bed; prints the merged summary."""
    import argparse

    from bodyguards.sim.metrics import format_summary

    defaults = TestbedConfig()
    parser = argparse.ArgumentParser(prog="bodyguards testbed", description=__doc__.split("\n\n")[0])
    parser.add_argument("mission", nargs="?", default=defaults.mission)
    parser.add_argument("--robots", type=int, default=defaults.robots)
    parser.add_argument("--seed", type=int, default=defaults.seed)
    parser.add_argument("--method", default=defaults.method)
    parser.add_argument("--rate", type=float, default=defaults.rate, help="simulated seconds per wall second")
    parser.add_argument("--loss", type=float, default=defaults.loss, help="share lost on links that hold")
    parser.add_argument("--rate-kbit", type=float, default=defaults.rate_kbit, help="each host's cap [kbit/s]")
    parser.add_argument("--delay-ms", type=float, default=defaults.delay_ms, help="one-way delay of every frame")
    parser.add_argument("--startup", type=float, default=defaults.startup_s, help="[s] before mission time 0")
    parser.add_argument("--out", default=defaults.out)
    parser.add_argument("--restart", default="", metavar="ROBOT@T",
                        help="kill every process on ROBOT's host at mission time T [s], start it again")
    parser.add_argument("--down", type=float, default=defaults.down_s, help="[s] the restarted host stays dead")
    parser.add_argument("--clean", action="store_true",
                        help="only remove what test beds whose referee was killed left behind, and exit")
    a = parser.parse_args(argv)
    if a.clean:
        print("removed: " + (", ".join(remove_orphans()) or "nothing"))
        return 0
    # SIGTERM ends the mission as Ctrl-C does: through the clean-up (hosts, processes, air).
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    try:
        cfg = TestbedConfig(a.mission, a.robots, a.seed, a.method, a.rate, a.loss, a.rate_kbit, a.delay_ms,
                            a.startup, a.out, a.restart, a.down)
        result = Referee(cfg).run()
    except (ValueError, OSError, RuntimeError) as err:
        print(f"bodyguards testbed: {err}", file=sys.stderr)
        return 2
    print(format_summary(result))
    bed = result["testbed"]
    print(f"radio link changes {bed['radio_link_changes']}, link bytes sent {bed['link_bytes_sent']}")
    print(f"wrote {Path(cfg.out) / 'summary.json'}")
    return 0 if result.get("status") == "reached" else 1


if __name__ == "__main__":
    sys.exit(main())
