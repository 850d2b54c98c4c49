"""Animation: a performance made into FAPs at any instant (animate: keyframes at phoneme
onsets, Eq. 1 tweens, expressions, clamped by the FAP rules; sampled into frames) and the
gestures a speaker makes without speaking (idle: blinks, brow raises).

May import: core.
"""
