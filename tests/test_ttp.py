"""Text to phonemes: CMUdict in the paper's symbols, weak forms, stress, rules for the rest."""

import pytest

from snhc_gl.core.errors import SnhcError
from snhc_gl.ttp import Pause, Word, transcribe, words_of
from snhc_gl.ttp.lexicon import sound_from_arpabet


def symbols(text):
    return [" ".join(w.symbols) for w in words_of(transcribe(text))]


def test_fig5_welcome_to_here():
    # The paper's Fig. 5: /wEHlkAXm/ /tUH/ /HHIYr/
    assert symbols("Welcome to here") == ["w EH l k AX m", "t UH", "HH IY r"]


def test_stress_is_kept_on_vowels_only():
    welcome = words_of(transcribe("Welcome"))[0]
    assert [(s.symbol, s.stress) for s in welcome.sounds] == [
        ("w", None), ("EH", 1), ("l", None), ("k", None), ("AX", 0), ("m", None)]


def test_arpabet_mapping_schwa_and_velar_nasal():
    assert sound_from_arpabet("AH0").symbol == "AX"
    assert sound_from_arpabet("AH1").symbol == "AH"
    assert sound_from_arpabet("NG").symbol == "nx"
    assert symbols("thing") == ["TH IH nx"]


def test_function_words_reduce_inside_a_phrase_but_not_at_its_end():
    words = words_of(transcribe("I want to go to"))
    assert words[2].source == "weak form" and words[2].symbols == ("t", "UH")
    assert words[-1].source == "lexicon" and words[-1].symbols == ("t", "UW")


def test_the_before_a_vowel():
    assert symbols("the apple the pear")[0] == "DH IY"
    assert symbols("the apple the pear")[2] == "DH AX"


def test_lookup_is_case_insensitive():
    assert symbols("HELLO") == symbols("hello")


def test_punctuation_becomes_pauses_of_two_lengths():
    toks = transcribe("One, two. Three")
    kinds = [t.long if isinstance(t, Pause) else t.text for t in toks]
    assert kinds == ["One", False, "two", True, "Three"]


def test_unknown_words_go_through_the_rules():
    word = words_of(transcribe("zorbleflax"))[0]
    assert word.source == "rules"
    assert word.symbols[0] == "z" and word.symbols[-2:] == ("k", "s")
    assert sum(1 for s in word.sounds if s.stress == 1) == 1


@pytest.mark.parametrize("text", ["", "   ", "\n\t", "?!...", "12 ,"[2:]])
def test_nothing_to_speak_is_an_error(text):
    with pytest.raises(SnhcError):
        transcribe(text)


def test_tokens_are_words_and_pauses():
    assert all(isinstance(t, (Word, Pause)) for t in transcribe("a b, c."))
