"""espeak-ng speech: audio and phoneme onsets from one phoneme sequence."""

import numpy as np
import pytest

from snhc_gl.core.errors import SnhcError
from snhc_gl.speech import synth
from snhc_gl.ttp import transcribe, words_of


@pytest.fixture(scope="module")
def spoken():
    return synth.synthesize(transcribe("Welcome to here. My boy likes apples, and pie!"))


def test_audio_is_22050_hz_mono_int16(spoken):
    assert spoken.sample_rate == 22050
    assert spoken.samples.dtype == np.int16 and spoken.samples.ndim == 1
    assert 2.0 < spoken.duration < 6.0
    assert np.abs(spoken.samples).max() > 3000  # it is speech, not silence


def test_onsets_are_monotonic_and_inside_the_audio(spoken):
    starts = [p.start for p in spoken.phonemes]
    assert starts == sorted(starts)
    assert spoken.phonemes[0].start == 0.0
    assert spoken.phonemes[-1].end == pytest.approx(spoken.duration)
    for a, b in zip(spoken.phonemes, spoken.phonemes[1:]):
        assert a.end == pytest.approx(b.start)  # no gaps, no overlaps
        assert a.end > a.start


def test_every_phoneme_of_the_text_is_timed_in_order(spoken):
    tokens = transcribe("Welcome to here. My boy likes apples, and pie!")
    want = [s.symbol for w in words_of(tokens) for s in w.sounds]
    got = [p.symbol for p in spoken.phonemes if p.symbol != "_"]
    assert got == want


def test_punctuation_pauses_are_silence(spoken):
    silences = [p for p in spoken.phonemes if p.symbol == "_"]
    long_ones = [p for p in silences if p.end - p.start > 0.1]
    assert len(long_ones) >= 2  # after "here." and after "apples,"
    for p in long_ones[:2]:
        a, b = (int(t * spoken.sample_rate) for t in (p.start + 0.03, p.end - 0.03))
        assert np.abs(spoken.samples[a:b].astype(int)).mean() < 200


def test_stress_marks_reach_espeak():
    text = synth.phoneme_text(transcribe("Welcome to here"))
    assert text == "[[w|'E|l|k|@|m t|U h|'i:|r]]"


def test_rate_changes_the_duration():
    toks = transcribe("This sentence is spoken at two different rates.")
    slow, fast = synth.synthesize(toks, rate_wpm=120), synth.synthesize(toks, rate_wpm=260)
    assert slow.duration > 1.5 * fast.duration


def test_pitch_changes_the_voice_not_the_words():
    toks = transcribe("Pitch test")
    low, high = synth.synthesize(toks, pitch=10), synth.synthesize(toks, pitch=90)
    assert [p.symbol for p in low.phonemes] == [p.symbol for p in high.phonemes]
    assert not np.array_equal(low.samples[:len(high.samples)], high.samples[:len(low.samples)])


@pytest.mark.parametrize("kw", [{"rate_wpm": 10}, {"rate_wpm": 1000}, {"pitch": -1},
                                {"pitch": 101}])
def test_out_of_range_settings_are_bad_input(kw):
    with pytest.raises(SnhcError):
        synth.synthesize(transcribe("hello"), **kw)


def test_every_synthesis_of_a_process_gives_the_same_samples():
    """espeak's statics drift within a process; later syntheses run in forked children."""
    from snhc_gl.speech import espeak
    runs = [espeak.synthesize("Bob put my map on the car.", "en-us", 175, 50) for _ in range(3)]
    for samples, rate, events in runs[1:]:
        assert np.array_equal(samples, runs[0][0]) and events == runs[0][2]


def test_a_synthesis_after_reading_phonemes_is_a_fresh_processes():
    # espeak's own front end moves the same statics: a first synthesis after it, in a
    # process that had read phonemes (a benchmark, a test beside the others), once shifted
    # its phoneme events and so the visemes of every frame.
    import subprocess
    import sys
    code = ("import sys; from snhc_gl.speech import espeak\n"
            "if sys.argv[1] == 'read': espeak.text_to_phonemes('hello there', 'en-us')\n"
            "print(espeak.synthesize('Good morning, and welcome.', 'en-us', 175, 50)[2])")
    said = [subprocess.run([sys.executable, "-c", code, how], capture_output=True, text=True,
                           check=True).stdout for how in ("fresh", "read")]
    assert said[0] == said[1] and said[0].count("(") > 10


def test_the_synthesis_server_reports_errors_and_survives_its_own_death():
    from snhc_gl.speech import espeak
    espeak.synthesize("Hi.", "en-us", 175, 50)  # so that what follows runs in the server
    with pytest.raises(ValueError, match="no voice"):
        espeak.synthesize("Hi.", "xx-nonesuch", 175, 50)
    server = espeak._zygote().proc
    server.kill()
    server.wait()
    samples, _, _ = espeak.synthesize("Hi.", "en-us", 175, 50)  # by a new server
    assert espeak._zygote().proc.pid != server.pid
    assert len(samples) > 1000
