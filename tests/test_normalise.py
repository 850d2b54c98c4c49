"""The normaliser: real-world text to the words that are spoken (at least 40 cases)."""

import logging
import tracemalloc

import pytest

from snhc_gl.core.errors import SnhcError
from snhc_gl.ttp import Pause, transcribe, words_of
from snhc_gl.ttp.normalise import normalise, pronounceable
from snhc_gl.ttp.numbers import cardinal, ordinal
from snhc_gl.ttp.rules import rule_table


def spoken(text):
    return " ".join(w.text.lower() for w in words_of(transcribe(text)))


CASES = [
    # cardinals
    ("7", "seven"), ("13", "thirteen"), ("42", "forty two"), ("100", "one hundred"),
    ("1,250", "one thousand two hundred fifty"), ("1000000", "one million"),
    ("3,000,000,005", "three billion five"),
    # ordinals
    ("1st", "first"), ("2nd", "second"), ("3rd", "third"), ("22nd", "twenty second"),
    ("101st", "one hundred first"), ("40th", "fortieth"), ("12th", "twelfth"),
    # decimals and negatives
    ("3.14", "three point one four"), ("0.5", "zero point five"), ("-7", "minus seven"),
    ("-12.5", "minus twelve point five"),
    # years
    ("1999", "nineteen ninety nine"), ("1905", "nineteen oh five"),
    ("2000", "two thousand"), ("2008", "two thousand eight"), ("2024", "twenty twenty four"),
    ("1800", "eighteen hundred"), ("in 1066", "in ten sixty six"),
    # times
    ("7:30", "seven thirty"), ("7:05", "seven oh five"), ("7:00", "seven o'clock"),
    ("10:45 pm", "ten forty five p m"), ("6:15am", "six fifteen a m"),
    # currency
    ("$3.50", "three dollars and fifty cents"), ("$1", "one dollar"),
    ("$0.99", "ninety nine cents"), ("£20", "twenty pounds"), ("€2.05", "two euros and five cents"),
    ("$3.5 million", "three point five million dollars"),
    # percentages
    ("45%", "forty five percent"), ("3.5%", "three point five percent"),
    # abbreviations
    ("Dr. Smith", "doctor smith"), ("Mr. and Mrs. Jones", "mister and missus jones"),
    ("St. Louis", "saint louis"), ("apples, pears, etc.", "apples pears et cetera"),
    ("Prof. Brown vs. Dr. Green", "professor brown versus doctor green"),
    ("No. 5", "number five"), ("say no.", "say no"), ("i.e. this", "that is this"),
    ("e.g. that", "for example that"),
    # acronyms
    ("FBI", "f b i"), ("NASA", "nasa"), ("the ZQX", "the z q x"), ("XKCD", "x k c d"), ("the UN", "the u n"),
    ("U.S.A.", "u s a"),
    # addresses
    ("www.example.com", "w w w dot example dot com"),
    ("https://example.org/news", "example dot org slash news"),
    ("bob.smith@mail.com", "bob dot smith at mail dot com"),
    # hyphens, apostrophes, ranges, symbols
    ("well-known", "well known"), ("don't", "don't"), ("rock & roll", "rock and roll"),
    ("1990-1995", "nineteen ninety to nineteen ninety five"),
    ("\u2018quoted\u2019 words", "quoted words"), ("it\u2019s", "it's"),
    # Unicode letters folded
    ("caf\u00e9 na\u00efve", "cafe naive"), ("Zo\u00eb", "zoe"),
]


@pytest.mark.parametrize("text,expected", CASES)
def test_normaliser(text, expected):
    assert spoken(text) == expected


def test_there_are_at_least_forty_cases():
    assert len(CASES) >= 40


def test_punctuation_pauses_reach_the_tokens():
    toks = transcribe("Wait, really? Yes \u2014 truly\u2026 done")
    kinds = ["L" if t.long else "S" for t in toks if isinstance(t, Pause)]
    assert kinds == ["S", "L", "S", "L"]


def test_unspeakable_characters_are_dropped_with_one_warning(caplog):
    with caplog.at_level(logging.WARNING, logger="snhc_gl"):
        assert spoken("Hello \U0001F600 world \u4f60\u597d") == "hello world"
    assert len(caplog.records) == 1 and "3 characters" in caplog.records[0].getMessage()


def test_nothing_speakable_is_bad_input():
    for text in ("\U0001F600\U0001F600", "\u4f60\u597d", "...", "  "):
        with pytest.raises(SnhcError):
            transcribe(text)


def test_sources_say_where_a_word_came_from():
    toks = {w.text: w.source for w in words_of(transcribe("Dr. Zorbleflax paid 5 cats"))}
    assert toks == {"doctor": "normaliser", "Zorbleflax": "rules", "paid": "lexicon",
                    "five": "normaliser", "cats": "lexicon"}


def test_possessives_and_plurals_of_known_words():
    def syms(text):
        return " ".join(words_of(transcribe(text))[0].symbols)
    assert syms("Hopper's") == "HH AA p ER z"
    assert syms("watches") == "w AA CH AX z" or syms("watches").endswith("IH z")
    assert syms("dictionaries").endswith("z")


def test_number_words_helpers():
    assert cardinal(0) == ["zero"] and cardinal(90) == ["ninety"]
    assert ordinal(21) == ["twenty", "first"] and ordinal(30) == ["thirtieth"]
    assert pronounceable("NASA") and pronounceable("UNESCO")
    assert not pronounceable("FBI") and not pronounceable("XKCD")


def test_tags_survive_normalisation():
    pieces = normalise("[joy 12] Good $5 morning").pieces
    assert [p.kind for p in pieces][:1] == ["tag"] and pieces[0].text == "joy 12"


def test_fig5_sentence_is_still_exact():
    assert [" ".join(w.symbols) for w in words_of(transcribe("Welcome to here"))] == [
        "w EH l k AX m", "t UH", "HH IY r"]


@pytest.mark.long
def test_100k_characters_in_bounded_memory():
    """Its speed is bench/ttp_eval.py's words/s."""
    para = ("On 3 May 2024 at 7:30 pm, Dr. Ada Quill paid $12.50 (45% off) for 3 books "
            "about NASA, the FBI and www.example.com; zorbleflaxes were not included. ")
    text = (para * (100_000 // len(para) + 1))[:100_000]
    rule_table()  # the letter-to-sound table (~100 MB) is loaded once, not per text
    tracemalloc.start()
    toks = transcribe(text)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert len(words_of(toks)) > 15_000
    assert peak < 200 * 2 ** 20
