"""Speech: the espeak-ng binding (espeak, run in a server process), synthesis of Table 1
phonemes with their onsets (synth), espeak-ng reading a text in its own language and timing
its IPA phonemes (espeak_reads), the language list (languages), the voices (voices: the one
registry of kinds; flite and piper_voice the two besides espeak-ng), and one front end per
kind of language behind one interface (front_ends: words of a text, speak, time a
recording).

    lang = languages.find("de"); reader = front_end(lang)   # speech.front_ends
    tokens, speech = reader.speak(reader.transcribe("Guten Morgen.", lang), lang, 175, 50)

May import: core, ttp, recorded.
"""
