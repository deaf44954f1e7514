"""Safe YAML loading that remembers where each key was written (internal)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Tuple, Union

import yaml

from bodyguards.world.errors import WorldError

KeyPath = Tuple[Union[str, int], ...]


def load_mapping(path: Path) -> Tuple[Dict[str, Any], Dict[KeyPath, int]]:
    """Read a YAML file whose top level is a mapping, with ``yaml.SafeLoader`` only.

    Returns:
        ``(doc, lines)``: the mapping (keys as strings) and the 1-based line of every
        key path, e.g. ``lines[("adversaries", 1, "risk_range")]``; mapping keys
        appear as their YAML text, sequence items as their index; ``lines[()]`` is
        where the top-level mapping starts.

    Raises:
        WorldError: when the file cannot be read, is not valid YAML (with the line),
            holds several documents, repeats a key, or is not a mapping.
    """
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as err:
        raise WorldError(f"cannot read: {err.strerror or err}", path) from None
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        doc = loader.construct_document(node) if node is not None else None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None) or getattr(err, "context_mark", None)
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise WorldError(f"invalid YAML: {problem}", path, mark.line + 1 if mark else None) from None
    except (RecursionError, TypeError, ValueError, OverflowError) as err:
        raise WorldError(f"invalid YAML: {err}", path) from None
    finally:
        loader.dispose()
    if not isinstance(doc, dict):
        raise WorldError("expected a mapping of keys at the top level", path, 1)
    lines: Dict[KeyPath, int] = {(): node.start_mark.line + 1}  # () is the document itself
    _index(node, (), lines, path)
    return {str(k): v for k, v in doc.items()}, lines


def _index(node: yaml.Node, prefix: KeyPath, lines: Dict[KeyPath, int], path: Path, depth: int = 0) -> None:
    if depth > 50:
        return
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for key_node, value_node in node.value:
            key = str(key_node.value) if isinstance(key_node, yaml.ScalarNode) else "?"
            line = key_node.start_mark.line + 1
            if key in seen and key != "?" and key_node.tag != "tag:yaml.org,2002:merge":
                name = ".".join(str(p) for p in (*prefix, key))
                raise WorldError(f"{name}: duplicate key", path, line)
            seen.add(key)
            lines.setdefault((*prefix, key), line)
            _index(value_node, (*prefix, key), lines, path, depth + 1)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines.setdefault((*prefix, i), item.start_mark.line + 1)
            _index(item, (*prefix, i), lines, path, depth + 1)
