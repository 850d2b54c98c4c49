"""The SNHC parameter stream: a talking head sent as phonemes and animation events at a few
hundred bit/s instead of as video (the paper's virtual-conferencing idea).

    from snhc_gl.stream.session import read_all
    utterances, reader = read_all(Path("talk.snhc").read_bytes())   # [(Header, Performance)]

codec.py says what an utterance is on the wire (arithmetic-coded events, arith.py),
packets.py how it is framed (sync marker, CRC), session.py how packets make a stream, and
link.py carries streams over TCP (send, receive, relay). docs/stream.md is the format.

May import: core, recorded (a recording's audio is decoded as any recording is); neither
animation nor rendering: a receiver, a relay or another player decodes without drawing.
"""
