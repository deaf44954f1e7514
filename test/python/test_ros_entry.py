"""The node scripts' start-up (bodyguards.ros.entry): which interpreter runs the nodes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from bodyguards.ros import entry

ROOT = Path(__file__).resolve().parents[2]


def test_the_venv_is_the_explicit_one_or_the_source_trees(monkeypatch):
    monkeypatch.setenv("BODYGUARDS_PYTHON", "/opt/elsewhere/bin/python")
    assert entry.venv_python() == "/opt/elsewhere/bin/python"
    monkeypatch.delenv("BODYGUARDS_PYTHON")
    expected = ROOT / ".venv" / "bin" / "python"
    assert entry.venv_python() == (str(expected) if expected.is_file() else None)


def test_the_current_interpreter_counts_as_running_in_itself():
    assert entry._running_in(sys.executable)


def _prefixes(python: str) -> tuple[str, str]:
    """``(sys.prefix, sys.base_prefix)`` of an interpreter."""
    out = subprocess.run([python, "-c", "import sys; print(sys.prefix); print(sys.base_prefix)"],
                         capture_output=True, text=True, check=True)
    prefix, base = out.stdout.split("\n")[:2]
    return prefix, base


def test_a_script_started_by_the_system_python_goes_on_in_the_venv(tmp_path):
    # The project's venv (made by `make build`), whichever interpreter runs pytest.
    venv = ROOT / ".venv" / "bin" / "python"
    assert venv.is_file(), f"{venv}: missing; run make build"
    prefix, base = _prefixes(str(venv))
    assert prefix != base, f"{venv} is not a venv"
    # A stand-in node (the real ones need a master) that reports the interpreter it ends up in.
    script = tmp_path / "which"
    script.write_text(
        "import sys, types\n"
        "from bodyguards.ros import entry\n"
        "entry.venv_python = lambda: sys.argv[1]\n"
        "node = types.ModuleType('bodyguards.ros.which')\n"
        "node.main = lambda: print(sys.prefix, sys.argv[2:]) or 0\n"
        "sys.modules['bodyguards.ros.which'] = node\n"
        "entry.run('which')\n")
    system = Path(base) / "bin" / "python3"
    out = subprocess.run([str(system), str(script), str(venv), "__name:=x"], capture_output=True, text=True,
                         check=True, env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin"})
    assert out.stdout.strip() == f"{prefix} ['__name:=x']"
