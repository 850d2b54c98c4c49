"""Every bound on what snhc-gl accepts, in one table (the README's "Limits" lists them).

Each keeps one kind of input from costing unbounded memory or time, or from reaching a
library that cannot take it: libespeak-ng overruns fixed buffers on a word of about 110
phonemes or 410 letters (measured; espeak-ng PR #2495 fixes one such overflow), a GL
texture has a largest side, and a stream of a few bytes must not ask for hours of video.
"""

#: Text: characters of one request (about 3.5 hours of speech).
MAX_TEXT_CHARS = 200_000
#: A longer run of letters is read as pieces of this many letters each.
MAX_WORD_LETTERS = 40
#: Phonemes of one word reaching espeak-ng or read from a stream (espeak fails near 110).
MAX_WORD_PHONEMES = 64

#: Images (face photos, scenes) and videos: pixels a side. A larger photo is refused before
#: it is decoded; scale it down first.
MIN_SIDE, MAX_SIDE = 64, 4096

#: Streams: bytes of one word's text, events of one utterance, one phoneme's, silence's or
#: gesture's length, one utterance's length, a whole stream's length and size.
MAX_WORD_BYTES = 255
MAX_EVENTS = 200_000
MAX_EVENT_MS = 10_000
MAX_UTTERANCE_SECONDS = 1200
MAX_STREAM_SECONDS = 4 * 3600
MAX_STREAM_BYTES = 16 * 2 ** 20
MAX_AUDIO_BYTES = 8 * 2 ** 20  # one recorded utterance's Opus audio (20 min is 3.6 MB)

#: Recorded speech (say --audio): seconds of one recording, checked from its header and
#: again while it is decoded (3 hours: about 1 GB of samples at 48 kHz). A stream's
#: recording is one utterance, so MAX_UTTERANCE_SECONDS bounds it there.
MAX_RECORDING_SECONDS = 3 * 3600

#: .fap files: frames, and bytes read before the header's promise is checked.
MAX_FAP_FRAMES = 1_000_000

#: SSML: the longest `<break>` (a stream codes a pause in whole ms up to MAX_EVENT_MS), and
#: how deep elements may nest.
MAX_BREAK_SECONDS = 10
MAX_SSML_DEPTH = 32
