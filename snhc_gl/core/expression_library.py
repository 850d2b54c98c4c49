"""The expression library: which expressions there are, by FAP 2 number, and their FAPs.

The built-in one is assets/expressions.json (MPEG-4's six and the seed's three). A user's
file (`--expressions FILE.json`) adds expressions or replaces built-in ones by name:

    {"expressions": {"smug": {"shows": "...", "faps": {"12": 200, "59": 240}},
                     "joy": {"faps": {...}}}}

FAPs are low-level ones (3-68) in FAPU at intensity 15, as in the built-in file. Added
expressions take the next numbers, up to MAX_EXPRESSIONS in all (neutral is 0). The library
in force is a context variable (`using`): a command, a batch job or a received stream sets
it for what it renders; the stream's header carries what a library changes in the built-in
one (`as_json`, `from_json`), so the receiver draws the sender's expressions.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import SnhcError
from .fap import N_FAPS, fap_vector
from .limits import json_of, number
from .paths import asset_path

MAX_EXPRESSIONS = 16  # FAP 2's expression_select is 4 bits
MAX_FAP = 1000  # FAPU: larger would tear the 2-D mesh (the built-in ones stay under 500)
NAME = re.compile(r"[a-z][a-z0-9_-]{0,23}")


@dataclass(frozen=True)
class Library:
    names: tuple[str, ...]  # by number, "neutral" first
    faps: tuple[dict[int, float], ...]  # by number, at intensity 15
    shows: tuple[str, ...]

    @functools.cached_property
    def vectors(self) -> dict[int, np.ndarray]:
        return {k: fap_vector(f) for k, f in enumerate(self.faps)}

    def as_json(self) -> str:
        """What it changes in the built-in library, as a file of its own would say it
        (what a stream's header carries; `from_json` makes it again)."""
        base = builtin()
        changed = {n: {"shows": s, "faps": {str(k): v for k, v in f.items()}}
                   for n, s, f in zip(self.names[1:], self.shows[1:], self.faps[1:])
                   if n not in base.names or base.faps[base.names.index(n)] != f}
        return json.dumps({"expressions": changed}, separators=(",", ":"))


@functools.cache
def builtin() -> Library:
    data = json.loads(asset_path("expressions.json").read_text(encoding="utf-8"))
    entries = sorted((int(k), d) for k, d in data["expressions"].items())
    assert [k for k, _ in entries] == list(range(1, len(entries) + 1)), \
        "expressions.json must number its expressions 1, 2, ..."
    return Library(("neutral",) + tuple(d["name"] for _, d in entries),
                   ({},) + tuple({int(n): v for n, v in d["faps"].items()} for _, d in entries),
                   ("",) + tuple(d["shows"] for _, d in entries))


_current: contextvars.ContextVar[Library | None] = contextvars.ContextVar("expressions",
                                                                          default=None)


def current() -> Library:
    return _current.get() or builtin()


@contextlib.contextmanager
def using(library: Library | None):
    """The library in force inside the block (None: the built-in one)."""
    token = _current.set(library)
    try:
        yield
    finally:
        _current.reset(token)


def with_file(path: Path) -> Library:
    """The built-in library with a user's file's expressions added or replacing; SnhcError
    (one line) for a file that is not one."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise SnhcError(f"cannot read the expressions {path}: {exc.strerror}") from None
    return with_text(data, f"the expressions {path}")


def with_text(data: bytes, where: str) -> Library:
    """As with_file, of a file's bytes (`where` names it in messages)."""
    return merged(builtin(), _expressions(json_of(data, where), where), where)


def from_json(text: str) -> Library:
    """The library a stream's header carries (its changes to the built-in one)."""
    where = "the stream's expressions"
    return merged(builtin(), _expressions(json_of(text, where), where), where)


def _expressions(data, where: str) -> dict:
    given = data.get("expressions") if isinstance(data, dict) else None
    if not isinstance(given, dict):
        raise SnhcError(f"cannot read {where}: it is not a JSON object with \"expressions\"")
    return given


def merged(base: Library, given: dict, where: str) -> Library:
    names, faps, shows = list(base.names), list(base.faps), list(base.shows)
    for name, entry in given.items():
        if not isinstance(name, str) or not NAME.fullmatch(name) or name == "neutral":
            raise SnhcError(f"{where}: {str(name)[:30]!r} is not a name for an expression "
                            "(lower-case letters, digits, - or _; not neutral)")
        if not isinstance(entry, dict) or not isinstance(entry.get("faps"), dict):
            raise SnhcError(f"{where}: {name} needs \"faps\": {{FAP number: value}}")
        values = {number(k, f"{where}: {name}'s low-level FAP", 3, N_FAPS, whole=True):
                  number(v, f"{where}: {name} moves FAP {str(k)[:4]} by", -MAX_FAP, MAX_FAP)
                  for k, v in entry["faps"].items()}
        text = str(entry.get("shows", ""))[:300]
        if name in names:
            k = names.index(name)
            faps[k], shows[k] = values, text or shows[k]
        elif len(names) >= MAX_EXPRESSIONS:
            raise SnhcError(f"{where}: {name} would be expression {len(names) + 1}; FAP 2 "
                            f"has room for {MAX_EXPRESSIONS - 1} besides neutral")
        else:
            names.append(name)
            faps.append(values)
            shows.append(text)
    return Library(tuple(names), tuple(faps), tuple(shows))
