"""Table 1 and Table 2 of the paper, exactly."""

import pytest

from snhc_gl.core.phonetics import (PHONEMES, PhonemeClass, TABLE1, VISEMES, split_diphthong,
                                    viseme_of)

# The paper's Table 1, transcribed independently of the module: (class, symbol, example).
PAPER_TABLE1 = """
COP p pin|b bin|t tin meter|d dig|k kin|g give
COA CH chin|JH edge
COF f fork|v vat|TH thin|DH this|s sin|z zing|SH shin|ZH azure|HH hit
CSN m aim|n pan|nx thing
CSL r red|l lid elbow
CSG w wasp|y yard
VC IH pit|EH pet|AE pat|OW go|AH cut|UH book
VS AX about
VF IY ease|EY ate|AY tie|OY toy|UW lose|AW foul|ER furs|AA car|AO cause
"""


def paper_rows():
    for line in PAPER_TABLE1.strip().splitlines():
        cls, rest = line.split(" ", 1)
        for cell in rest.split("|"):
            sym, example = cell.split(" ", 1)
            yield cls, sym, example


def test_table1_has_the_40_phonemes_in_the_papers_order_with_classes_and_examples():
    rows = list(paper_rows())
    assert len(rows) == 40 == len(TABLE1)
    assert [(p.cls.name, p.symbol, p.example) for p in TABLE1] == rows


def test_table1_counts_24_consonants_13_vowels_3_diphthongs():
    consonants = [p for p in TABLE1 if not p.is_vowel]
    diphthongs = [p for p in TABLE1 if p.is_diphthong]
    assert len(consonants) == 24
    assert [p.symbol for p in diphthongs] == ["AY", "OY", "AW"]
    assert len([p for p in TABLE1 if p.is_vowel]) - len(diphthongs) == 13


def test_decompositions_as_table1_writes_them():
    assert PHONEMES["CH"].parts == ("t", "SH")
    assert PHONEMES["JH"].parts == ("d", "ZH")
    assert PHONEMES["AY"].parts == ("AA", "IH")
    assert PHONEMES["OY"].parts == ("AO", "IH")
    assert PHONEMES["AW"].parts == ("AA", "UH")


def test_classes_are_the_nine_of_fig2():
    assert [c.name for c in PhonemeClass] == ["COP", "COA", "COF", "CSN", "CSL", "CSG",
                                              "VC", "VS", "VF"]


PAPER_TABLE2 = {
    1: "p b m", 2: "f v", 3: "TH DH", 4: "t d y", 5: "k g", 6: "CH JH SH ZH", 7: "s z",
    8: "n l nx", 9: "r w", 10: "AA AH", 11: "EH AE EY HH", 12: "IH IY", 13: "OW", 14: "UH",
    15: "UW", 16: "AX", 17: "ER", 18: "AO",
}


def test_table2_exactly_plus_silence():
    assert {v: " ".join(s) for v, s in VISEMES.items() if v} == PAPER_TABLE2
    assert VISEMES[0] == ()
    assert viseme_of("_") == 0


def test_every_non_diphthong_phoneme_has_exactly_one_viseme():
    covered = [s for syms in VISEMES.values() for s in syms]
    assert len(covered) == len(set(covered)) == 37
    for p in TABLE1:
        if p.is_diphthong:
            with pytest.raises(KeyError):
                viseme_of(p.symbol)
        else:
            assert p.symbol in VISEMES[viseme_of(p.symbol)]


@pytest.mark.parametrize("sym,first,second", [("AY", "AA", "IH"), ("OY", "AO", "IH"),
                                              ("AW", "AA", "UH")])
def test_diphthongs_split_with_the_shorter_part_first(sym, first, second):
    (a, s0, e0), (b, s1, e1) = split_diphthong(sym, 1.0, 1.5)
    assert (a, b) == (first, second)
    assert s0 == 1.0 and e0 == s1 and e1 == 1.5
    assert e0 - s0 < e1 - s1


def test_monophthongs_are_not_split():
    assert split_diphthong("IY", 0.2, 0.4) == [("IY", 0.2, 0.4)]


def test_the_viseme_enum_names_table_2s_phonemes():
    from snhc_gl.core.phonetics import Viseme
    assert [v.value for v in Viseme] == list(VISEMES)
    for v, symbols in VISEMES.items():
        assert Viseme(v).name == ("_".join(symbols).upper() or "SILENCE")


def test_the_fap_enum_is_the_fap_table():
    from snhc_gl.core.fap import Fap, fap_table
    assert {f.value: f.name.lower() for f in Fap if f.value >= 3} == \
        {n: spec.name for n, spec in fap_table().items()}
    assert Fap.VISEME == 1 and Fap.EXPRESSION == 2
