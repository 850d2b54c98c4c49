"""The vocabulary every layer shares: errors, data paths and input bounds (`limits`); the
paper's tables (phonetics: Tables 1-2; ipa: espeak-ng's phonemes to visemes; fap: the 68
FAPs and the rules every frame obeys; expression: FAP 2's expressions); the plain data that
stages pass on (tokens: words, sounds, pauses, marks; performance: a timed performance and
its gestures, on the millisecond grid); and the output transaction (files: every output
written under a temporary name and published when the whole run succeeded).

    from snhc_gl.core.phonetics import viseme_of
    viseme_of("AA"), viseme_of("/ɑ/")   # Table 2's viseme of a Table 1 or an IPA phoneme

May import: nothing of snhc_gl outside core (so any stage, the stream or another tool can
share it without loading a stage).
"""
