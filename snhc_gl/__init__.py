"""snhc-gl: text-driven MPEG-4 SNHC talking head."""

__version__ = "0.1.0"
