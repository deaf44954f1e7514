"""Start-up of the node scripts: run them with the interpreter that has the project's packages.

ROS runs node scripts with its own Python (``/usr/bin/python3``: rospy and the message
packages), while numpy 2, OR-Tools and OpenCV live in the project's virtual environment
(created from that same interpreter with ``--system-site-packages``, so it sees rospy too).
A script started outside the venv re-executes itself with the venv's interpreter, keeping
its arguments (``__name:=``, remappings) and environment. This module imports only the
standard library, so it works under either interpreter.

The venv is ``$BODYGUARDS_PYTHON`` if set, else ``.venv/bin/python`` of the source tree
this package was imported from (the catkin devel space points there); with neither, the
node runs in the current interpreter.
"""

from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path
from typing import Optional


def venv_python() -> Optional[str]:
    """The interpreter nodes should run in, or None to stay in this one."""
    explicit = os.environ.get("BODYGUARDS_PYTHON")
    if explicit:
        return explicit
    candidate = Path(__file__).resolve().parents[3] / ".venv" / "bin" / "python"
    return str(candidate) if candidate.is_file() else None


def _running_in(python: str) -> bool:
    here = Path(sys.prefix).resolve()
    there = Path(python).expanduser()
    # A venv's interpreter is <venv>/bin/python; compare prefixes, not (symlinked) binaries.
    return here == there.parent.parent.resolve() or Path(sys.executable) == there


def run(node: str) -> None:
    """Runs ``bodyguards.ros.<node>:main``, in the venv's interpreter."""
    python = venv_python()
    if python and not _running_in(python) and not os.environ.get("BODYGUARDS_REEXEC"):
        os.environ["BODYGUARDS_REEXEC"] = "1"  # never loop if that interpreter is not a venv
        os.execv(python, [python, sys.argv[0], *sys.argv[1:]])
    module = importlib.import_module(f"bodyguards.ros.{node}")
    sys.exit(module.main())
