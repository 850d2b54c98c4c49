"""The semiotic classes of US English text (after Sproat and Jaitly's text normalisation
classes, and what newsroom style guides read): one table, CLASSES, of what each class looks
like in text (a regular expression) and how it is read (the words; "," is a short pause).
normalise.py finds them in running text, first class first; SSML's say-as names one
(SAY_AS) and reads its text as that class.

    for c in CLASSES: c.name, c.pattern, c.read(text, before)   # before: the word before it
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable

from .numbers import (cardinal, decade, digits, fraction, house, number, ordinal, year)

MONTHS = ("january february march april may june july august september october november "
          "december").split()
_MONTH = (r"(?:Jan(?:uary)?|Feb(?:ruary)?|Mar(?:ch)?|Apr(?:il)?|May|June?|July?|Aug(?:ust)?"
          r"|Sep(?:t(?:ember)?)?|Oct(?:ober)?|Nov(?:ember)?|Dec(?:ember)?)")
CURRENCY = {"$": ("dollar", "dollars", "cent", "cents"),
            "£": ("pound", "pounds", "penny", "pence"),
            "€": ("euro", "euros", "cent", "cents"), "¥": ("yen", "yen", "sen", "sen")}
MONEY_SCALES = {"thousand": "thousand", "million": "million", "billion": "billion",
                "trillion": "trillion", "k": "thousand", "m": "million", "mn": "million",
                "bn": "billion", "b": "billion", "tn": "trillion", "t": "trillion"}
#: Units after a number: (singular, plural). Case matters (5 G is not 5 g).
UNITS = {
    "km/h": ("kilometer per hour", "kilometers per hour"), "kph": ("kilometer per hour",
                                                                   "kilometers per hour"),
    "mph": ("mile per hour", "miles per hour"), "mpg": ("mile per gallon", "miles per gallon"),
    "°F": ("degree fahrenheit", "degrees fahrenheit"),
    "°C": ("degree celsius", "degrees celsius"), "°": ("degree", "degrees"),
    "km": ("kilometer", "kilometers"), "cm": ("centimeter", "centimeters"),
    "mm": ("millimeter", "millimeters"), "m": ("meter", "meters"), "mi": ("mile", "miles"),
    "ft": ("foot", "feet"), "sq ft": ("square foot", "square feet"), "yd": ("yard", "yards"),
    "kg": ("kilogram", "kilograms"), "mg": ("milligram", "milligrams"), "g": ("gram", "grams"),
    "lb": ("pound", "pounds"), "lbs": ("pound", "pounds"), "oz": ("ounce", "ounces"),
    "L": ("liter", "liters"), "ml": ("milliliter", "milliliters"),
    "mL": ("milliliter", "milliliters"), "gal": ("gallon", "gallons"),
    "TB": ("terabyte", "terabytes"), "GB": ("gigabyte", "gigabytes"),
    "MB": ("megabyte", "megabytes"), "kB": ("kilobyte", "kilobytes"),
    "GHz": ("gigahertz", "gigahertz"), "MHz": ("megahertz", "megahertz"),
    "kHz": ("kilohertz", "kilohertz"), "Hz": ("hertz", "hertz"),
    "kWh": ("kilowatt hour", "kilowatt hours"), "kW": ("kilowatt", "kilowatts"),
    "MW": ("megawatt", "megawatts"), "GW": ("gigawatt", "gigawatts"),
    "ms": ("millisecond", "milliseconds"), "sec": ("second", "seconds"),
    "hrs": ("hour", "hours"), "hr": ("hour", "hours"), "x": ("times", "times"),
    "%": ("percent", "percent"),
}
#: Fractions people say as words of their own.
SAID_FRACTIONS = {"24/7": "twenty four seven", "9/11": "nine eleven",
                  "50/50": "fifty fifty", "20/20": "twenty twenty"}
TLDS = "com|org|net|edu|gov|mil|int|io|co|uk|us|ca|au|de|fr|es|it|nl|eu|info|biz|tv|ai|app|dev|news"
STREETS = ("St|Street|Ave|Avenue|Rd|Road|Blvd|Boulevard|Ln|Lane|Dr|Drive|Way|Ct|Court|Pl|Place|"
           "Pkwy|Parkway|Sq|Square|Ter|Terrace|Hwy|Highway|Broadway")
_NUM = r"\d{1,3}(?:,\d{3})+(?:\.\d+)?|\d+(?:\.\d+)?"
#: Parts of an address said as words though their letters would be spelled.
ADDRESS_SAID = {"co", "com", "org", "net", "gov", "io"}
ADDRESS_WORDS = {".": "dot", "/": "slash", "@": "at", ":": "colon", "_": "underscore",
                 "-": "dash", "~": "tilde", "?": "question mark", "=": "equals", "&": "and"}


@dataclass(frozen=True)
class Class:
    name: str
    pattern: str
    read: Callable[[str, str], list[str]]  # (the text, the word before it) -> words


def _month(name: str) -> str:
    key = name.lower().rstrip(".")[:3]
    return next(m for m in MONTHS if m.startswith(key))


def _day_year(day: int, yr: str | None) -> list[str]:
    out = ordinal(day)
    if yr:
        y = int(yr)
        out += year(y) if len(yr) == 4 else (["oh"] + cardinal(y) if y < 10 else cardinal(y))
    return out


def read_date(text: str, before: str = "") -> list[str]:
    """12/25/2023, 2024-01-02, Jan. 5, 1984, 5 January 1984, March 3rd: month, day (as an
    ordinal), year; a day before its month is 'the fifth of january'."""
    t = text.strip()
    if m := re.fullmatch(r"(\d{4})-(\d{1,2})-(\d{1,2})", t):
        return [MONTHS[int(m[2]) - 1]] + _day_year(int(m[3]), m[1])
    if m := re.fullmatch(r"(\d{1,2})[/.](\d{1,2})[/.](\d{4}|\d{2})", t):
        return [MONTHS[int(m[1]) - 1]] + _day_year(int(m[2]), m[3])
    if m := re.fullmatch(rf"({_MONTH})\.?\s+(\d{{1,2}})(?:st|nd|rd|th)?(?:,?\s+(\d{{4}}))?", t):
        return [_month(m[1])] + _day_year(int(m[2]), m[3])
    if m := re.fullmatch(rf"(\d{{1,2}})(?:st|nd|rd|th)?\s+(?:of\s+)?({_MONTH})\.?"
                         rf"(?:,?\s+(\d{{4}}))?", t):
        return ["the"] + ordinal(int(m[1])) + ["of", _month(m[2])] + \
            (year(int(m[3])) if m[3] else [])
    return number_words(t)


def read_time(text: str, before: str = "") -> list[str]:
    """3:30 pm -> three thirty p m; 9 a.m. -> nine a m; 7:00 -> seven o'clock; 14:05 ->
    fourteen oh five; 14:00 -> fourteen hundred."""
    m = re.fullmatch(r"(\d{1,2})(?::(\d{2}))?(?::(\d{2}))?\s?(?:([aApP])\.?\s?[mM]\.?)?",
                     text.strip())
    h, mins, secs, half = int(m[1]), int(m[2] or 0), m[3], m[4]
    words = cardinal(h)
    if mins == 0 and not secs:
        words += [] if half else (["hundred"] if h > 12 or h == 0 else ["o'clock"])
    else:
        words += ["oh"] + cardinal(mins) if mins < 10 else cardinal(mins)
    if secs:
        words += ["and"] + cardinal(int(secs)) + ["second" if int(secs) == 1 else "seconds"]
    return words + ([half.lower(), "m"] if half else [])


def read_telephone(text: str, before: str = "") -> list[str]:
    """Digit by digit in its groups, a short pause between them: 555-1234 -> five five five,
    one two three four; 0 is 'oh'; an 800 group is 'eight hundred'."""
    out: list[str] = ["plus"] if text.strip().startswith("+") else []
    for group in re.findall(r"\d+", text):
        if out and out[-1] != "plus":
            out.append(",")
        out += [digits(group[0])[0], "hundred"] if re.fullmatch(r"[2-9]00", group) else \
            digits(group, "oh")
    return out


def read_money(text: str, before: str = "") -> list[str]:
    """$4.50 -> four dollars and fifty cents; $1.2 million, $3bn -> one point two million
    dollars, three billion dollars; 50¢ -> fifty cents."""
    t = text.replace(" ", "")
    if t.endswith("¢"):
        n = int(t[:-1])
        return cardinal(n) + ["cent" if n == 1 else "cents"]
    symbol = next(s for s in CURRENCY if s in t)
    amount = t.split(symbol, 1)[1]
    one, many, sub_one, sub_many = CURRENCY[symbol]
    m = re.fullmatch(r"([\d,]*\.?\d*)([A-Za-z]*)", amount)
    amount, scale = m[1], MONEY_SCALES.get(m[2].lower(), "")
    if scale:
        return number(amount) + [scale, many]
    whole, _, frac = amount.replace(",", "").partition(".")
    units, cents = int(whole or 0), int((frac + "00")[:2]) if frac else 0
    words = []
    if units or not cents:
        words += cardinal(units) + [one if units == 1 else many]
    if cents:
        words += (["and"] if units else []) + cardinal(cents) + [sub_one if cents == 1
                                                                else sub_many]
    return words


def read_measure(text: str, before: str = "") -> list[str]:
    """A number and its unit: 5 km -> five kilometers; 72°F -> seventy two degrees
    fahrenheit; 1 kg -> one kilogram; 3x -> three times; 45% -> forty five percent."""
    m = re.fullmatch(rf"(-?(?:{_NUM}))\s?(.+)", text.strip())
    value, unit = m[1], UNITS[m[2]]
    return number(value) + (unit[0] if value in ("1", "-1") else unit[1]).split()


def read_fraction(text: str, before: str = "") -> list[str]:
    """3/4 -> three quarters; 1 1/2 -> one and a half; 24/7 -> twenty four seven."""
    t = text.strip()
    if t in SAID_FRACTIONS:
        return SAID_FRACTIONS[t].split()
    m = re.fullmatch(r"(?:(\d+)\s+)?(\d+)/(\d+)", t)
    whole, num, den = m[1], int(m[2]), int(m[3])
    if whole and num >= den:  # two numbers, not a mixed fraction
        return cardinal(int(whole)) + read_fraction(t.split()[-1])
    if 1 <= num <= 12 and 16 < den <= 31:  # 12/25: a month and its day
        return [MONTHS[num - 1]] + ordinal(den)
    if den == 0:
        return cardinal(num) + ["slash", "zero"]
    words = fraction(num, den)
    if whole:
        words = cardinal(int(whole)) + ["and"] + (["a"] + words[1:] if num == 1 else words)
    return words


def read_range(text: str, before: str = "") -> list[str]:
    """10-15 -> ten to fifteen; 1990-1995; a score (won 3-2) reads the same."""
    a, b = re.split(r"\s?[-\u2013]\s?", text.strip(), maxsplit=1)
    return number(a) + ["to"] + number(b)


def read_address(text: str, before: str = "") -> list[str]:
    """The number of a house on a street: 1600 -> sixteen hundred; 221 -> two twenty one."""
    return house(int(text))


def read_electronic(text: str, before: str = "") -> list[str]:
    """URLs, e-mail addresses, domains: www.example.com/news -> w w w dot example dot com
    slash news (a part that cannot be read as a word is spelled: normalise.py decides;
    here each part is marked by a leading '#')."""
    t = re.sub(r"^https?://", "", text)
    out = []
    for part in re.split(r"([./@:_\-~?=&])", t):
        if not part:
            continue
        if part in ADDRESS_WORDS:
            out.append(ADDRESS_WORDS[part])
        elif part.isdigit():
            out += digits(part)
        else:
            out.append(part.lower() if part.lower() in ADDRESS_SAID else "#" + part)
    return out


def read_ordinal(text: str, before: str = "") -> list[str]:
    return ordinal(int(re.sub(r"[^\d]", "", text)))


def read_decade(text: str, before: str = "") -> list[str]:
    return decade(text.replace("\u2019", "'"))


def number_words(text: str, before: str = "") -> list[str]:
    """A cardinal, decimal or negative number (grouped thousands too); 1000-2099 a year."""
    return number(text.strip().replace("\u2212", "-"))


def read_digits(text: str, before: str = "") -> list[str]:
    return digits(text)


def read_cardinal(text: str, before: str = "") -> list[str]:
    return number_words(re.sub(r"[^\d.,-]", "", text) or "0")


_UNIT = "|".join(re.escape(u) for u in sorted(UNITS, key=len, reverse=True))

#: The classes, in the order they are tried in running text (the first that matches).
CLASSES = (
    Class("electronic", rf"(?:https?://|www\.)[^\s,;!?\"()]+[^\s,;!?\"().:]"
                        rf"|[A-Za-z0-9._%+-]+@[A-Za-z0-9.-]+\.[A-Za-z]{{2,}}"
                        rf"|\b[A-Za-z0-9-]+(?:\.[A-Za-z0-9-]+)*\.(?:{TLDS})\b(?:/[^\s,;!?\"()]*"
                        rf"[^\s,;!?\"().:])?", read_electronic),
    Class("date", rf"\b\d{{4}}-\d{{1,2}}-\d{{1,2}}\b|\b\d{{1,2}}/\d{{1,2}}/(?:\d{{4}}|\d{{2}})\b"
                  rf"|\b{_MONTH}\.?\s+\d{{1,2}}(?:st|nd|rd|th)?\b(?:,?\s+\d{{4}}\b)?"
                  rf"|\b\d{{1,2}}(?:st|nd|rd|th)?\s+(?:of\s+)?{_MONTH}\b\.?(?:,?\s+\d{{4}}\b)?",
          read_date),
    Class("time", r"\b\d{1,2}:\d{2}(?::\d{2})?(?:\s?[aApP]\.?\s?[mM]\b\.?)?"
                  r"|\b\d{1,2}\s?[aApP]\.?[mM]\b\.?", read_time),
    Class("telephone", r"\+\d{1,3}(?:[\s.-]\d{2,4}){2,4}\b|\b1-\d{3}-\d{3}-\d{4}\b"
                       r"|(?:\(\d{3}\)\s?|\b\d{3}[.-])?\b\d{3}[.-]\d{4}\b", read_telephone),
    Class("money", rf"[$£€¥]\s?(?:{_NUM})(?:\s?(?:thousand|million|billion|trillion)\b"
                   rf"|(?:k|m|mn|bn|b|tn|K|M|B)\b)?|\b\d+¢", read_money),
    Class("measure", rf"-?(?:{_NUM})\s?(?:{_UNIT})(?![A-Za-z])", read_measure),
    Class("fraction", r"\b(?:\d+\s+)?\d{1,3}/\d{1,3}\b", read_fraction),
    Class("decade", r"(?:'|\u2019)\d0s\b|\b(?:1\d|20)\d0'?s\b|\b\d0s\b", read_decade),
    Class("ordinal", r"\b\d{1,3}(?:,\d{3})*(?:st|nd|rd|th)\b", read_ordinal),
    Class("range", r"\b\d{1,4}\s?[-\u2013]\s?\d{1,4}\b", read_range),
    Class("address", rf"\b\d{{1,5}}(?=\s+(?:[A-Z][a-z]+\s+){{1,3}}(?:{STREETS})\b)",
          read_address),
    Class("cardinal", rf"(?<![\w.])[-\u2212]?(?:{_NUM})|(?<![\w.])\.\d+|{_NUM}",
          number_words),
)
#: SSML say-as interpret-as values and the class that reads each (characters and digits are
#: spelled one by one: ssml.py).
SAY_AS = {"date": read_date, "time": read_time, "telephone": read_telephone,
          "currency": read_money, "money": read_money, "ordinal": read_ordinal,
          "cardinal": read_cardinal, "number": read_cardinal, "fraction": read_fraction,
          "unit": read_measure, "measure": read_measure, "address": read_address,
          "decade": read_decade, "digits": read_digits}
