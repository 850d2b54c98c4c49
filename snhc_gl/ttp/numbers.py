"""Numbers as US English says them: cardinals, ordinals, years, decimals, fractions,
decades, digits, house numbers and Roman numerals (the words, lower case; a "," between
them is a short pause)."""

from __future__ import annotations

import re

ONES = ("zero one two three four five six seven eight nine ten eleven twelve thirteen "
        "fourteen fifteen sixteen seventeen eighteen nineteen").split()
TENS = "_ _ twenty thirty forty fifty sixty seventy eighty ninety".split()
SCALES = ((10 ** 12, "trillion"), (10 ** 9, "billion"), (10 ** 6, "million"),
          (1000, "thousand"))
ORDINAL = {"one": "first", "two": "second", "three": "third", "five": "fifth",
           "eight": "eighth", "nine": "ninth", "twelve": "twelfth"}
#: Denominators said by their own names (one half, three quarters); the rest as ordinals.
DENOMINATORS = {2: ("half", "halves"), 4: ("quarter", "quarters")}
ROMAN = re.compile(r"M{0,3}(CM|CD|D?C{0,3})(XC|XL|L?X{0,3})(IX|IV|V?I{0,3})")
ROMAN_VALUES = {"M": 1000, "D": 500, "C": 100, "L": 50, "X": 10, "V": 5, "I": 1}


def cardinal(n: int) -> list[str]:
    if n < 0:
        return ["minus"] + cardinal(-n)
    if n < 20:
        return [ONES[n]]
    if n < 100:
        return [TENS[n // 10]] + ([ONES[n % 10]] if n % 10 else [])
    if n < 1000:
        return [ONES[n // 100], "hundred"] + (cardinal(n % 100) if n % 100 else [])
    for scale, name in SCALES:
        if n >= scale:
            rest = cardinal(n % scale) if n % scale else []
            return cardinal(n // scale) + [name] + rest
    raise AssertionError(n)


def ordinal(n: int) -> list[str]:
    words = cardinal(n)
    last = words[-1]
    if last in ORDINAL:
        words[-1] = ORDINAL[last]
    elif last.endswith("y"):
        words[-1] = last[:-1] + "ieth"
    else:
        words[-1] = last + "th"
    return words


def plural(words: list[str]) -> list[str]:
    """The last word made plural (seventy -> seventies, hundred -> hundreds, six -> sixes)."""
    last = words[-1]
    last = last[:-1] + "ies" if last.endswith("y") else last + ("es" if last.endswith("x")
                                                                else "s")
    return words[:-1] + [last]


def year(n: int) -> list[str]:
    """1999 -> nineteen ninety nine; 1905 -> nineteen oh five; 2000 -> two thousand;
    2024 -> twenty twenty four."""
    if 2000 <= n <= 2009 or n % 1000 == 0 or n < 100:
        return cardinal(n)
    return in_pairs(n)


def in_pairs(n: int) -> list[str]:
    """A number of three or four digits read as two: 1905 -> nineteen oh five; 1600 ->
    sixteen hundred; 221 -> two twenty one."""
    hi, lo = divmod(n, 100)
    if lo == 0:
        return cardinal(hi) + ["hundred"]
    return cardinal(hi) + (["oh"] + cardinal(lo) if lo < 10 else cardinal(lo))


def digits(text: str, zero: str = "zero") -> list[str]:
    return [zero if d == "0" else ONES[int(d)] for d in text if d.isdigit()]


def number(text: str) -> list[str]:
    """'-3.14' -> minus three point one four; '1,250' -> one thousand two hundred fifty;
    '.5' -> point five; a plain four-digit number from 1000 to 2099 is read as a year."""
    neg = text.startswith("-")
    body = text.lstrip("-").replace(",", "")
    whole, _, frac = body.partition(".")
    words: list[str] = []
    if whole:
        n = int(whole)
        if not neg and not frac and "," not in text and len(whole) == 4 and 1000 <= n <= 2099:
            words = year(n)
        elif len(whole) > 15:
            words = digits(whole)  # too long to say as one number
        else:
            words = cardinal(n)
    if frac:
        words += ["point"] + digits(frac)
    return (["minus"] if neg else []) + words


def fraction(numerator: int, denominator: int) -> list[str]:
    """3/4 -> three quarters; 1/2 -> one half; 5/8 -> five eighths."""
    one, many = DENOMINATORS.get(denominator, (None, None))
    if one is None:
        first = ordinal(denominator)
        one, many = " ".join(first), " ".join(plural(first))
    return cardinal(numerator) + (one if numerator == 1 else many).split()


def decade(text: str) -> list[str]:
    """'90s, 90s -> nineties; 1970s -> nineteen seventies; 1800s -> eighteen hundreds;
    2000s -> two thousands."""
    body = text.lstrip("'").rstrip("s").rstrip("'")
    n = int(body)
    return plural(cardinal(n) if len(body) == 2 else year(n))


def house(n: int) -> list[str]:
    """A house number in pairs: 123 -> one twenty three; 1600 -> sixteen hundred;
    4059 -> forty fifty nine; 10 -> ten."""
    return cardinal(n) if n < 100 or n >= 10000 else in_pairs(n)


def roman(text: str) -> int | None:
    """The value of a Roman numeral written by the usual rules (IV, not IIII); None if
    `text` is not one."""
    if not text or not ROMAN.fullmatch(text):
        return None
    values = [ROMAN_VALUES[c] for c in text]
    return sum(-v if i + 1 < len(values) and v < values[i + 1] else v
               for i, v in enumerate(values))
