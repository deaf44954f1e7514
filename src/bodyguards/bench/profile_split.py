"""Where a profiled run's time goes: the split of ``tottime`` among the parts of the loop.

    python -m cProfile -o run.prof .venv/bin/bodyguards run worlds/office.yaml --robots 3 --seed 0 --out /tmp/x
    python -m bodyguards.bench.profile_split run.prof

Parts: the C++ core (``bodyguards._core`` calls), numpy, the LP (OR-Tools), the simulator's
bookkeeping (``bodyguards/sim``, ``Knowledge``'s observe and merge), the planning memo
(``bodyguards/memo.py``), strategy overhead (the rest of ``bodyguards``), and start-up and
everything else (imports, ``argparse``, ...).
"""

from __future__ import annotations

import pstats
import sys
from collections import defaultdict
from typing import Dict, List, Tuple

_START_UP = ("compile", "_imp.", "marshal", "posix.", "io.open", "exec", "__build_class__", "_io.")
PARTS = ("core (C++)", "numpy", "LP (OR-Tools)", "simulator bookkeeping", "planning memo", "strategy overhead",
         "start-up and other")


def part_of(filename: str, name: str) -> str:
    """The part of the loop a profiled function belongs to."""
    if "bodyguards._core" in name:
        return "core (C++)"
    if "ortools" in filename or "pywraplp" in name or "linear_solver" in filename:
        return "LP (OR-Tools)"
    if "numpy" in filename or "numpy" in name:
        return "numpy"
    if "/bodyguards/sim/" in filename or "/bodyguards/agent/knowledge.py" in filename:
        return "simulator bookkeeping"
    if filename.endswith("bodyguards/memo.py") or "tobytes" in name:
        return "planning memo"
    if "/bodyguards/" in filename:
        return "strategy overhead"
    if filename == "~" and not any(word in name for word in _START_UP):
        return "strategy overhead"  # builtins (math.dist, any, sorted, ...) called by the strategy
    return "start-up and other"


def split(path: str) -> Tuple[float, Dict[str, float], List[Tuple[float, str]]]:
    """Total ``tottime`` [s], per part [s], and the ten costliest functions of profile ``path``."""
    stats = pstats.Stats(path).stats  # {(file, line, name): (cc, nc, tt, ct, callers)}
    parts: Dict[str, float] = defaultdict(float)
    top = []
    for (filename, line, name), (_, _, tottime, _, _) in stats.items():
        parts[part_of(filename, name)] += tottime
        top.append((tottime, f"{name} ({filename.rsplit('/', 1)[-1]}:{line})"))
    top.sort(reverse=True)
    return sum(parts.values()), dict(parts), top[:10]


def main(argv: List[str]) -> int:
    """Prints the split of each profile named in ``argv``."""
    for path in argv:
        total, parts, top = split(path)
        print(f"{path}: {total:.2f} s")
        for part in PARTS:
            print(f"  {part:<24} {parts.get(part, 0.0):7.2f} s  {100 * parts.get(part, 0.0) / total:5.1f} %")
        print("  costliest:")
        for tottime, what in top:
            print(f"    {tottime:7.2f} s  {what}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
