"""Runs a set of benchmark runs on a process pool or a Dask cluster, resuming from ``runs.csv``.

Both back ends are a :class:`concurrent.futures.Executor` (a Dask ``Client`` provides one through
``get_executor``), so the submission, collection and recording code is one code path, and the
work itself is always :func:`bodyguards.bench.runs.run_task`.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Set, Tuple

from bodyguards.bench.runs import RunKey, row_key, run_key, run_task
from bodyguards.bench.runs_csv import RunsFile

Task = Callable[..., Dict[str, Any]]
PR_SET_PDEATHSIG = 1  # linux/prctl.h


@dataclass(frozen=True)
class RunSpec:
    """One run to do: the arguments of :func:`run_task`.

    Attributes:
        world: mission YAML path or name in ``worlds/``.
        method: method name.
        robots: team size.
        seed: jitter seed.
        overrides: ``(field, value)`` pairs of overrides (:func:`~bodyguards.bench.runs.run_task`).
    """

    world: str
    method: str
    robots: int
    seed: int
    overrides: Tuple[Tuple[str, Any], ...] = ()

    @classmethod
    def make(cls, world: str, method: str, robots: int, seed: int,
             overrides: Optional[Mapping[str, float]] = None) -> RunSpec:
        """A spec with ``overrides`` given as a mapping."""
        return cls(world, method, int(robots), int(seed), tuple(sorted((overrides or {}).items())))

    def key(self) -> RunKey:
        """The run's identity in ``runs.csv``."""
        return run_key(self.world, self.method, self.robots, self.seed, dict(self.overrides))

    def args(self) -> Tuple[Any, ...]:
        """Positional arguments of :func:`run_task`."""
        return (self.world, self.method, self.robots, self.seed, dict(self.overrides))

    def label(self) -> str:
        """Short human-readable name."""
        extra = "".join(f" {k}={v:g}" if isinstance(v, (int, float)) else f" {k}={v}" for k, v in self.overrides)
        return f"{self.key()[0]} {self.method} robots={self.robots} seed={self.seed}{extra}"


@dataclass
class SweepReport:
    """What a sweep did.

    Attributes:
        total: runs asked for.
        skipped: runs already in ``runs.csv``.
        executed: runs done and recorded now.
        errors: ``(spec, reason)`` of runs that raised (not recorded; a resume retries them).
        repaired_bytes: bytes of a truncated last line cut off ``runs.csv``.
        interrupted: Ctrl-C stopped the sweep before every run was done.
        wall_s: wall time of the sweep [s].
    """

    total: int
    skipped: int
    executed: int = 0
    errors: List[Tuple[RunSpec, str]] = field(default_factory=list)
    repaired_bytes: int = 0
    interrupted: bool = False
    wall_s: float = 0.0


def _init_worker(parent: int) -> None:
    """Pool worker set-up: Ctrl-C is the parent's business, and a worker dies with its parent.

    Without the parent-death signal, workers of a parent killed with SIGKILL would wait forever on
    the task queue (each holds the queue's other end open), competing with the resumed sweep.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        return
    if os.getppid() != parent:  # pragma: no cover - the parent died before prctl
        os._exit(1)


@contextmanager
def open_executor(workers: Optional[int] = None, scheduler: Optional[str] = None) -> Iterator[Executor]:
    """The executor runs go to: a Dask cluster at ``scheduler``, else a local process pool.

    Args:
        workers: pool size (default: all cores); ignored with ``scheduler``.
        scheduler: a Dask scheduler address (``tcp://host:8786``); imports Dask only then.
    """
    if scheduler:
        from dask.distributed import Client

        with Client(scheduler) as client:
            yield client.get_executor(pure=False)
        return
    # fork: workers inherit the loaded C++ core and never re-run the `bodyguards` entry script.
    context = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(workers or os.cpu_count() or 1, mp_context=context, initializer=_init_worker,
                             initargs=(os.getpid(),)) as pool:
        yield pool


def run_sweep(specs: Sequence[RunSpec], runs: RunsFile, executor: Executor, task: Task = run_task,
              progress: bool = True) -> SweepReport:
    """Runs every spec not yet in ``runs``, appending each row as soon as its run finishes.

    Args:
        specs: the runs of the sweep.
        runs: the ``runs.csv`` to resume from and append to.
        executor: where runs execute (see :func:`open_executor`).
        task: the work function, :func:`run_task` unless a test substitutes it.
        progress: show a progress bar over runs on a terminal.

    Returns:
        Counts of skipped, executed and failed runs.
    """
    t0 = time.perf_counter()
    done = {row_key(row) for row in runs.load()}
    pending = [spec for spec in specs if spec.key() not in done]
    report = SweepReport(total=len(specs), skipped=len(specs) - len(pending), repaired_bytes=runs.repaired)
    bar = _bar(len(specs), report.skipped, progress)
    futures = {executor.submit(task, *spec.args()): spec for spec in pending}
    recorded: Set[Future] = set()
    try:
        _collect(list(futures), futures, recorded, runs, report, bar)
    except KeyboardInterrupt:
        report.interrupted = True
        for future in futures:
            future.cancel()  # runs not started yet; running ones go on
        remaining = [f for f in futures if f not in recorded and not f.cancelled()]
        print(f"\ninterrupted: finishing {len(remaining)} running runs (Ctrl-C again to abandon them)",
              file=sys.stderr)
        _collect(remaining, futures, recorded, runs, report, bar)
    finally:
        if bar is not None:
            bar.close()
        report.wall_s = time.perf_counter() - t0
    return report


def sweep_command(specs: Sequence[RunSpec], runs: RunsFile, workers: Optional[int],
                  scheduler: Optional[str], task: Task = run_task, progress: bool = True) -> Optional[SweepReport]:
    """:func:`run_sweep` for a command: the report, or None after a one-line error (I/O, no scheduler)."""
    try:
        with open_executor(workers, scheduler) as executor:
            return run_sweep(specs, runs, executor, task=task, progress=progress)
    except ImportError as err:
        if not scheduler:
            raise
        print(f"error: --scheduler needs dask.distributed (in requirements.txt): {err}", file=sys.stderr)
        return None
    except OSError as err:
        where = f" (Dask scheduler {scheduler})" if scheduler else ""
        print(f"error{where}: {str(err).splitlines()[0] if str(err) else type(err).__name__}", file=sys.stderr)
        return None


def print_figures(stats: Any, text: Callable[[], str], report: SweepReport, runs: RunsFile, as_json: bool) -> int:
    """A bench's figures: ``stats`` as JSON, or ``text()`` with the sweep's line; returns the exit status."""
    import json

    if as_json:
        print(json.dumps(stats, indent=2))
    else:
        print(text())
        print(format_report(report))
        print(f"wrote {runs.path}")
    return sweep_status(report)


def _collect(wait_for: List[Future], specs: Mapping[Future, RunSpec], recorded: Set[Future], runs: RunsFile,
             report: SweepReport, bar) -> None:
    for future in as_completed(wait_for):
        if future.cancelled() or future in recorded:
            continue
        recorded.add(future)
        spec = specs[future]
        error = future.exception()
        if error is None:
            runs.append(future.result())
            report.executed += 1
        else:
            reason = f"{type(error).__name__}: {error}".splitlines()[0]
            report.errors.append((spec, reason))
            print(f"error: {spec.label()}: {reason}", file=sys.stderr)
        if bar is not None:
            bar.update(1)
            bar.set_postfix_str(spec.label(), refresh=False)


def _bar(total: int, initial: int, enabled: bool):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is in requirements.txt
        return None
    return tqdm(total=total, initial=initial, unit="run", file=sys.stderr,
                disable=not (enabled and sys.stderr.isatty()))


def format_report(report: SweepReport, runs_name: str = "runs.csv") -> str:
    """One line: runs done now, skipped, failed, wall time."""
    text = (f"{report.total} runs: {report.executed} run now, {report.skipped} already in {runs_name}, "
            f"{len(report.errors)} failed; {report.wall_s:.1f} s wall")
    if report.executed and report.wall_s > 0:
        text += f" ({60.0 * report.executed / report.wall_s:.1f} runs per minute)"
    if report.repaired_bytes:
        text += f"; cut a truncated last line ({report.repaired_bytes} bytes) off {runs_name}"
    return text


def sweep_status(report: SweepReport) -> int:
    """Exit status: 130 if interrupted, 1 if a run failed, else 0."""
    if report.interrupted:
        print("interrupted: run the same command again to resume", file=sys.stderr)
        return 130
    return 1 if report.errors else 0


def plural(n: int, word: str) -> str:
    """``1 robot``, ``2 robots``."""
    return f"{n} {word}{'' if n == 1 else 's'}"
