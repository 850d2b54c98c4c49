"""The studio's voices: the menu (natural voices first, then by language and sex, the
characters and effects under "more") and a short sample of each, made on demand, one at a
time, and kept (a bounded number of them) for the visits after.

    menu()                       # [{"name", "label", "group"}], in the menu's order
    await samples.wav(name)      # bytes of a WAV; SnhcError for a name not in the menu
"""

from __future__ import annotations

import asyncio
from collections import OrderedDict

from ..core.errors import SnhcError
from ..engine import find_language, voice_listing, voice_sample

KEPT = 16  # samples kept in memory (each about 150-250 KB)
DEFAULT = ""  # the menu's first entry: the face's own voice, else the language's default


def menu() -> list[dict]:
    """The voices, grouped: natural ones, then the plain synthetic ones by language and
    sex, then the characters and effects ("more")."""
    entries = [{"name": DEFAULT, "label": "Default: the face's voice, natural where installed",
                "group": "Default"}]
    order = sorted(voice_listing(), key=lambda v: (v.more, not v.natural, v.languages != "any",
                                                   v.languages, v.sex, v.name))
    for v in order:
        language = "any language" if v.languages == "any" else _language_name(v.languages)
        who = f"{v.sex}, " if v.sex else ""
        group = ("More: characters and effects" if v.more else
                 f"Natural: {language}" if v.natural else f"Synthetic: {language}")
        entries.append({"name": v.name, "label": f"{v.name.partition(':')[2] or v.name} "
                        f"({who}{v.sample_rate // 1000} kHz)", "group": group})
    return entries


def names() -> set[str]:
    """The voices the studio offers (its menu's names): a request naming another is
    refused."""
    return {e["name"] for e in menu()}


def _language_name(codes: str) -> str:
    try:
        return find_language(codes.split()[0]).name
    except SnhcError:
        return codes


class Samples:
    """Each voice's sample, made once (one at a time, off the event loop) and kept."""

    def __init__(self):
        self._kept: OrderedDict[str, bytes] = OrderedDict()
        self._making = asyncio.Lock()

    async def wav(self, name: str) -> bytes:
        if name not in names():
            raise SnhcError("that voice is not one of this studio's voices")
        async with self._making:
            if name not in self._kept:
                data, _ = await asyncio.to_thread(voice_sample, name)  # "": the default
                self._kept[name] = data
                while len(self._kept) > KEPT:
                    self._kept.popitem(last=False)
            self._kept.move_to_end(name)
            return self._kept[name]
