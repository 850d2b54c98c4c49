"""snhc-gl's data files (installed as the package ``snhc_gl.assets``); see README.md here."""
