"""Whether a text is plainly in another language than the one it is to be read in: by its
script (most of its letters Cyrillic under --lang en-us) or by its stop words (most of its
short common words French). One warning line names the likely language and its --lang.

    guess(text) -> "fr" | "ru" | ... | None        # None: no plain answer
    warn_if_other(text, lang)                      # the warning, where it applies
"""

from __future__ import annotations

import logging
import re
import unicodedata
from collections import Counter

from ..core.errors import SnhcError
from . import languages

log = logging.getLogger("snhc_gl")

#: The commonest short words of the languages most often typed without their --lang.
STOP_WORDS = {
    "en-us": "the and is of to in that it was for on are with as be at this have from or by "
             "not but what all were we when your can said there".split(),
    "fr": "le la les et est une des du que qui pas pour dans sur avec il elle nous vous sont "
          "au aux ce cette mais ou je".split(),
    "de": "der die das und ist nicht ein eine ich sie mit auf für den dem des zu von sich auch "
          "es wir".split(),
    "es": "el la los las y es que de en un una por con para no se del al lo como su pero "
          "muy".split(),
    "it": "il lo la gli le e è che di un una per con non del della sono si ma anche "
          "questo".split(),
    "pt": "o os as e é que de um uma não com para do da em no na mas por se muito".split(),
    "nl": "de het een en is niet van ik je dat met op voor zijn die er ook maar wat".split(),
}
#: A script's language where several languages write it.
SCRIPT_LANGUAGE = {"CYRILLIC": "ru", "CJK": "cmn", "ARABIC": "ar", "DEVANAGARI": "hi",
                   "HIRAGANA": "ja", "KATAKANA": "ja", "LATIN": "en-us"}
MIN_WORDS = 5  # fewer: no guess from stop words
SHARE = 0.25  # the guessed language's stop words: at least this share of the words
LEAD = 2.0  # and this many times the next language's


def _script(text: str) -> str | None:
    """The script of most of the text's letters (None: no majority)."""
    scripts = Counter(unicodedata.name(ch, "?").split()[0] for ch in text if ch.isalpha())
    if not scripts:
        return None
    script, n = scripts.most_common(1)[0]
    return script if n > sum(scripts.values()) / 2 else None


def guess(text: str, script: str | None = None) -> str | None:
    """The language a text is plainly in (an espeak-ng code), or None (`script`: its
    script, where the caller found it already)."""
    script = script or _script(text)
    if script and script != "LATIN":
        code = SCRIPT_LANGUAGE.get(script)
        if code is None:
            code = next((la.code for la in languages.languages().values()
                         if script in la.scripts), None)
        return code
    words = re.findall(r"[^\W\d_]+", text.lower())
    if len(words) < MIN_WORDS:
        return None
    scores = sorted(((sum(w in set(stop) for w in words) / len(words), code)
                     for code, stop in STOP_WORDS.items()), reverse=True)
    (best, code), (second, _) = scores[0], scores[1]
    return code if best >= SHARE and best >= LEAD * second else None


def warn_if_other(text: str, lang: languages.Language) -> None:
    """One warning if the text is plainly in another language than `lang`."""
    script = _script(text)
    code = guess(text, script)
    if code is None:
        return
    try:
        other = languages.find(code)
    except SnhcError:  # a guess this snhc-gl cannot speak: nothing to suggest
        return
    if other.code.split("-")[0] == lang.code.split("-")[0] or script in lang.scripts \
            and script != "LATIN":
        return
    log.warning("the text looks like %s, not %s; give --lang %s (snhc-gl languages lists "
                "the codes)", other.name, lang.name, code)
