"""The letter-to-sound rules, the scorer and the evaluation script."""

import gzip
import json
import re
import sys
import zlib
from pathlib import Path

import pytest

from snhc_gl.app.cli import main
from snhc_gl.core.paths import asset_path
from snhc_gl.ttp import transcribe, words_of
from snhc_gl.ttp.rules import ORDER, letters_to_sounds, rule_table
from snhc_gl.ttp.score import edit_distance, espeak_to_arpabet, paper_to_arpabet, score

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))


def rules(word):
    return " ".join(s.symbol for s in letters_to_sounds(word))


@pytest.mark.parametrize("word,expected", [
    ("cat", "k AE t"), ("dog", "d AO g"), ("ship", "SH IH p"), ("thing", "TH IH nx"),
    ("make", "m EY k"), ("bright", "b r AY t"), ("station", "s t EY SH AX n"),
    ("phone", "f OW n"), ("jump", "JH AH m p"), ("quick", "k w IH k"),
])
def test_rules_alone_pronounce_regular_words(word, expected):
    assert rules(word) == expected


def test_rule_table_is_readable_data_in_the_nrl_style():
    with gzip.open(asset_path("lts_rules.txt.gz"), "rt") as fh:
        lines = [line.rstrip("\n") for line in fh if not line.startswith("#")]
    sounds = r"(-|[A-Za-z]+( [A-Za-z]+)?)"
    token = r"[a-z]:(-|[A-Za-z]+(\+[A-Za-z]+)?)"
    pattern = re.compile(rf"^((_ )?({token} )*)\[([a-z_])\] -> {sounds} [1-9][0-9]*$")
    bad = [line for line in lines if not pattern.match(line)]
    assert not bad, bad[:5]
    table = rule_table()
    assert sum(len(h.counts) for h in table.values()) == len(lines)
    for letter in "abcdefghijklmnopqrstuvwxyz_":  # every letter has context-free rules
        assert any(t.startswith(letter + ":") for t in table[""].counts)
    assert max(len(h.split()) for h in table) == ORDER - 1
    # the rules read as they should: a word-initial p that is silent is the p of ph, and
    # the h after it sounds f
    ph = table["_ p:-"].counts
    assert max(ph, key=ph.get) == "h:f"


@pytest.mark.long
def test_rules_were_learned_from_the_training_split_only():
    # Words the rules were induced from come out nearly as CMUdict has them; held-out
    # words do not. Were the held-out split learned too, the two would score alike.
    import ttp_eval
    refs = {}
    with gzip.open(asset_path("cmudict/cmudict.dict.gz"), "rt") as fh:
        for line in fh:
            head, _, rest = line.partition(" ")
            if head.isalpha() and len(head) >= 3 and zlib.crc32(head.encode()) % 97 < 2:
                refs[head] = [tuple(p.rstrip("012") for p in rest.split("#")[0].split())]
    train = [w for w in refs if zlib.crc32(w.encode()) % 10 != 0][:600]
    held = [w for w in ttp_eval.held_out()][::40]
    held_refs = ttp_eval.held_out()
    train_acc, _ = score((ttp_eval.ours(w), refs[w]) for w in train)
    held_acc, _ = score((ttp_eval.ours(w), held_refs[w]) for w in held)
    assert train_acc > held_acc + 0.15, (train_acc, held_acc)


def test_no_lexicon_uses_the_rules_for_every_word(capsys):
    assert main(["phonemes", "--json", "--no-lexicon", "the cat sat, 5"]) == 0
    rows = [r for r in json.loads(capsys.readouterr().out) if "word" in r]
    assert [r["source"] for r in rows] == ["rules", "rules", "rules", "normaliser"]
    assert rows[-1]["from"] == "5" and rows[-1]["word"] == "five"
    assert main(["phonemes", "--json", "the cat"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["source"] for r in rows] == ["weak form", "lexicon"]


def test_rules_give_every_word_one_stressed_vowel():
    for w in ("blorptastic", "mxyzptlk", "aaa", "strengths"):
        sounds = letters_to_sounds(w)
        assert sum(1 for s in sounds if s.stress == 1) <= 1
    assert words_of(transcribe("Zyxwv"))[0].sounds  # even unpronounceable input
    for w in ("the", "she", "by", "eye", "rhythm"):  # a syllable nucleus in every word
        assert any(s.stress is not None for s in letters_to_sounds(w)), w


# ---- the scorer ---------------------------------------------------------------------------

def test_edit_distance_on_hand_made_pairs():
    assert edit_distance("kitten", "sitting") == 3
    assert edit_distance([], ["A", "B"]) == 2
    assert edit_distance(["K", "AE", "T"], ["K", "AE", "T"]) == 0
    assert edit_distance(["K", "AE", "T"], ["K", "AA", "T", "S"]) == 2


def test_score_counts_any_pronunciation_as_right():
    pairs = [
        (("T", "AH", "M", "EY", "T", "OW"), [("T", "AH", "M", "AA", "T", "OW"),
                                             ("T", "AH", "M", "EY", "T", "OW")]),  # right
        (("K", "AE", "T"), [("K", "AE", "T", "S")]),  # 1 error of 4
        (("D", "AA", "G"), [("D", "AO", "G")]),  # 1 error of 3
    ]
    acc, per = score(pairs)
    assert acc == pytest.approx(1 / 3)
    assert per == pytest.approx(2 / 13)


def test_phoneme_maps():
    assert paper_to_arpabet(["AX", "nx", "k", "HH", "IY"]) == ("AH", "NG", "K", "HH", "IY")
    assert espeak_to_arpabet("h @ l 'oU") == ("HH", "AH", "L", "OW")
    assert espeak_to_arpabet("b 'V ? n-") == ("B", "AH", "T", "AH", "N")
    assert espeak_to_arpabet("s t 'A@ t") == ("S", "T", "AA", "R", "T")


@pytest.mark.long
def test_evaluation_script_runs_on_a_sample(capsys):
    import ttp_eval
    results = ttp_eval.main(["--sample", "200"])
    out = capsys.readouterr().out
    assert "snhc-gl rules" in out and "espeak-ng en-us" in out
    (acc, per, wps), (e_acc, e_per, _) = results.values()
    assert 0.55 < acc <= 1 and 0 < per < 0.12 and wps > 20
    assert 0.3 < e_acc <= 1 and 0 < e_per < 0.3
