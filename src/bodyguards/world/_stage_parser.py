"""Tokenizer and parser of the Player/Stage worldfile language (internal; see :mod:`stage`).

The grammar Stage's ``worldfile.cc`` accepts, with its semantics:

* ``#`` comments to the end of the line; double-quoted strings on one line; numbers;
  words (``[A-Za-z_][A-Za-z0-9_.-]*``, optionally with an index such as ``spose[0]``).
* ``include "file"`` anywhere: the file's tokens are spliced in (path relative to the
  including file, then to the main world file).
* ``define NAME BASE ( body )`` at the top level only. ``BASE`` is looked up when the
  define is read, so a define may shadow a built-in (``define floorplan model``) or its
  own previous definition.
* ``name value`` properties (value: number, string or ``[ vector ]``) and
  ``type ( body )`` models, nested to any depth. An instance's properties are its
  define chain's, root first, overridden by its own; its children are the chain's
  children followed by its own. Model types are looked up when the top-level instance
  is read, as Stage does, so a type must be defined before it is used.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterator, List, NamedTuple, Optional, Tuple, Union

from bodyguards.world.errors import WorldError

Scalar = Union[int, float, str]
Value = Union[int, float, str, Tuple[Scalar, ...]]

MAX_NESTING = 64
MAX_MODELS = 100_000

_LEXER = re.compile(
    r"""
    (?P<nl>\r\n|\r|\n)
    |(?P<ws>[ \t\f\v]+)
    |(?P<comment>\#[^\r\n]*)
    |(?P<string>"[^"\r\n]*")
    |(?P<badstring>"[^"\r\n]*)
    |(?P<number>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)(?![A-Za-z0-9_.+\-])
    |(?P<word>[A-Za-z_][A-Za-z0-9_.\-]*(?:\[\d+\])?)
    |(?P<punct>[()\[\]])
    """,
    re.VERBOSE | re.ASCII,
)
_INT = re.compile(r"[+-]?\d+", re.ASCII)


class Token(NamedTuple):
    """One lexical token: ``kind`` is word, number, string or the punctuation itself."""

    kind: str
    value: Scalar
    path: Path
    line: int


@dataclass(frozen=True)
class Property:
    """A property value with where it was written."""

    value: Value
    path: Path
    line: int


@dataclass
class StageModel:
    """A model instance with its define chain resolved.

    Attributes:
        type: the type name as written (``erratic``).
        types: that type and its bases, ending with the built-in (``erratic``, ``position``).
        props: merged properties: the chain's, root first, overridden by the instance's.
        children: nested models, the chain's first.
        path: file of the instance.
        line: line of the instance's type name.
    """

    type: str
    types: Tuple[str, ...]
    props: Dict[str, Property]
    children: List[StageModel]
    path: Path
    line: int

    @property
    def kind(self) -> str:
        """The built-in type at the root of the chain."""
        return self.types[-1]

    @property
    def name(self) -> Optional[str]:
        """The ``name`` property, or ``None``."""
        value = self.get("name")
        return value if isinstance(value, str) else None

    def is_a(self, type_name: str) -> bool:
        """True when ``type_name`` is the model's type or one of its bases."""
        return type_name in self.types

    def get(self, name: str, default: Optional[Value] = None) -> Optional[Value]:
        """The value of property ``name``, or ``default``."""
        prop = self.props.get(name)
        return default if prop is None else prop.value

    def walk(self) -> Iterator[StageModel]:
        """This model and all its descendants, depth first."""
        yield self
        for child in self.children:
            yield from child.walk()


@dataclass
class StageFile:
    """A parsed world file.

    Attributes:
        path: the main world file.
        settings: top-level properties (``resolution``, ``interval_sim``...).
        models: top-level model instances, in file order (``window`` included).
        defines: each defined type's chain, e.g. ``{"erratic": ("erratic", "position")}``.
        includes: every included file, in reading order.
    """

    path: Path
    settings: Dict[str, Property] = field(default_factory=dict)
    models: List[StageModel] = field(default_factory=list)
    defines: Dict[str, Tuple[str, ...]] = field(default_factory=dict)
    includes: List[Path] = field(default_factory=list)

    def walk(self) -> Iterator[StageModel]:
        """Every model, depth first."""
        for model in self.models:
            yield from model.walk()


@dataclass
class _Block:
    type_tok: Token
    items: List[Union[Tuple[Token, Property], _Block]]


@dataclass
class _Define:
    name: str
    base_name: str
    base: Optional[_Define]
    items: List[Union[Tuple[Token, Property], _Block]]

    def chain(self) -> Tuple[str, ...]:
        names = [self.name]
        define: Optional[_Define] = self
        while define is not None:
            if define.base_name != names[-1]:
                names.append(define.base_name)
            define = define.base
        return tuple(names)


def _read_text(path: Path, where: Optional[Token]) -> str:
    try:
        data = path.read_bytes()
    except OSError as err:
        if where is None:
            raise WorldError(f"cannot read world file: {err.strerror or err}", path) from None
        raise WorldError(f"cannot read include file '{path}': {err.strerror or err}", where.path, where.line) from None
    text = data.decode("utf-8", errors="replace")
    return text[1:] if text.startswith("\ufeff") else text


def _lex(text: str, path: Path) -> List[Token]:
    tokens: List[Token] = []
    line, pos, end = 1, 0, len(text)
    while pos < end:
        match = _LEXER.match(text, pos)
        if match is None:
            bad = re.match(r"\S{1,20}", text[pos:])
            snippet = bad.group(0) if bad else text[pos]
            raise WorldError(f"unexpected text {snippet!r}", path, line)
        kind, lexeme = match.lastgroup, match.group(0)
        if kind == "nl":
            line += 1
        elif kind == "badstring":
            raise WorldError("unterminated string (missing closing '\"' on this line)", path, line)
        elif kind == "string":
            tokens.append(Token("string", lexeme[1:-1], path, line))
        elif kind == "number":
            number: Scalar = int(lexeme) if _INT.fullmatch(lexeme) else float(lexeme)
            tokens.append(Token("number", number, path, line))
        elif kind == "word":
            tokens.append(Token("word", lexeme, path, line))
        elif kind == "punct":
            tokens.append(Token(lexeme, lexeme, path, line))
        pos = match.end()
    return tokens


def _tokenize(path: Path, main_dir: Path, stack: Tuple[Path, ...], includes: List[Path],
              where: Optional[Token] = None) -> List[Token]:
    raw = _lex(_read_text(path, where), path)
    out: List[Token] = []
    i = 0
    while i < len(raw):
        tok = raw[i]
        if not (tok.kind == "word" and tok.value == "include"):
            out.append(tok)
            i += 1
            continue
        if i + 1 >= len(raw) or raw[i + 1].kind != "string":
            raise WorldError('include: expected a quoted file name, as in include "robots.inc"', tok.path, tok.line)
        name = Path(str(raw[i + 1].value)).expanduser()
        candidates = [name] if name.is_absolute() else [path.parent / name, main_dir / name]
        target = next((c for c in candidates if c.is_file()), None)
        if target is None:
            raise WorldError(f"include file '{raw[i + 1].value}' not found", tok.path, tok.line)
        resolved = target.resolve()
        if resolved in stack:
            cycle = " -> ".join(p.name for p in (*stack, resolved))
            raise WorldError(f"include cycle: {cycle}", tok.path, tok.line)
        includes.append(target)
        out.extend(_tokenize(target, main_dir, (*stack, resolved), includes, tok))
        i += 2
    return out


def _describe(tok: Optional[Token]) -> str:
    if tok is None:
        return "end of file"
    if tok.kind == "string":
        return f'string "{tok.value}"'
    if tok.kind in ("word", "number"):
        return f"{tok.kind} '{tok.value}'"
    return f"'{tok.kind}'"


class _Parser:
    def __init__(self, tokens: List[Token], result: StageFile, builtins: frozenset) -> None:
        self.toks = tokens
        self.i = 0
        self.result = result
        self.builtins = builtins
        self.defines: Dict[str, _Define] = {}
        self.model_count = 0

    def peek(self, k: int = 0) -> Optional[Token]:
        j = self.i + k
        return self.toks[j] if j < len(self.toks) else None

    def take(self) -> Token:
        tok = self.toks[self.i]
        self.i += 1
        return tok

    def parse(self) -> None:
        while self.peek() is not None:
            tok = self.take()
            if tok.kind == ")":
                raise WorldError("unmatched ')'", tok.path, tok.line)
            if tok.kind != "word":
                raise WorldError(f"expected a setting, a model or 'define', found {_describe(tok)}", tok.path,
                                 tok.line)
            if tok.value == "define":
                self.parse_define(tok)
            elif self.peek() is not None and self.peek().kind == "(":
                block = self.parse_block(tok, 1)
                self.result.models.append(self.instantiate(block, 1))
            else:
                self.result.settings[str(tok.value)] = self.parse_value(tok)

    def parse_define(self, tok: Token) -> None:
        name, base, opener = self.peek(), self.peek(1), self.peek(2)
        if not (name and base and opener and name.kind == "word" and base.kind == "word" and opener.kind == "("):
            raise WorldError("define: expected 'define NAME BASE ( ... )'", tok.path, tok.line)
        self.i += 2
        block = self.parse_block(base, 1)
        base_define = self.defines.get(str(base.value))
        if base_define is None and base.value not in self.builtins:
            raise WorldError(f"unknown model '{base.value}'", base.path, base.line)
        define = _Define(str(name.value), str(base.value), base_define, block.items)
        self.defines[define.name] = define
        self.result.defines[define.name] = define.chain()

    def parse_block(self, type_tok: Token, depth: int) -> _Block:
        if depth > MAX_NESTING:
            raise WorldError(f"models nested deeper than {MAX_NESTING} levels", type_tok.path, type_tok.line)
        self.take()  # '('
        block = _Block(type_tok, [])
        while True:
            tok = self.peek()
            if tok is None:
                raise WorldError(f"unterminated block '{type_tok.value}' (missing ')')", type_tok.path, type_tok.line)
            self.i += 1
            if tok.kind == ")":
                return block
            if tok.kind != "word":
                raise WorldError(f"unexpected {_describe(tok)} in block '{type_tok.value}'", tok.path, tok.line)
            if tok.value == "define":
                raise WorldError("define is only allowed at the top level", tok.path, tok.line)
            nxt = self.peek()
            if nxt is not None and nxt.kind == "(":
                block.items.append(self.parse_block(tok, depth + 1))
            else:
                block.items.append((tok, self.parse_value(tok)))

    def parse_value(self, name: Token) -> Property:
        tok = self.peek()
        if tok is not None and tok.kind in ("number", "string"):
            self.i += 1
            return Property(tok.value, name.path, name.line)
        if tok is None or tok.kind != "[":
            raise WorldError(
                f"'{name.value}' needs a value (number, \"string\" or [ vector ]) or a ( block ), "
                f"found {_describe(tok)}",
                name.path,
                name.line,
            )
        opener = self.take()
        items: List[Scalar] = []
        while True:
            tok = self.peek()
            if tok is None:
                raise WorldError("unterminated vector (missing ']')", opener.path, opener.line)
            self.i += 1
            if tok.kind == "]":
                return Property(tuple(items), name.path, name.line)
            if tok.kind not in ("number", "string"):
                raise WorldError(f"unexpected {_describe(tok)} in vector '{name.value}' (missing ']'?)", tok.path,
                                 tok.line)
            items.append(tok.value)

    def instantiate(self, block: _Block, depth: int) -> StageModel:
        tok = block.type_tok
        if depth > MAX_NESTING:
            raise WorldError(f"models nested deeper than {MAX_NESTING} levels (a define containing itself?)",
                             tok.path, tok.line)
        self.model_count += 1
        if self.model_count > MAX_MODELS:
            raise WorldError(f"more than {MAX_MODELS} models", tok.path, tok.line)
        define = self.defines.get(str(tok.value))
        if define is None and tok.value not in self.builtins:
            raise WorldError(f"unknown model '{tok.value}'", tok.path, tok.line)
        chain: List[_Define] = []
        while define is not None:
            chain.append(define)
            define = define.base
        types = chain[0].chain() if chain else (str(tok.value),)
        model = StageModel(str(tok.value), types, {}, [], tok.path, tok.line)
        for items in [d.items for d in reversed(chain)] + [block.items]:
            for item in items:
                if isinstance(item, _Block):
                    model.children.append(self.instantiate(item, depth + 1))
                else:
                    model.props[str(item[0].value)] = item[1]
        return model


def parse(path: Path, builtins: frozenset) -> StageFile:
    """Parse the world file ``path`` (see the module docstring).

    Raises:
        WorldError: at ``file:line`` on any syntax error, unknown model type or
            missing include.
    """
    result = StageFile(path)
    tokens = _tokenize(path, path.parent, (path.resolve(),), result.includes)
    _Parser(tokens, result, builtins).parse()
    return result
