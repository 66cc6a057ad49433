"""The package's version, one definition for the package, the command line and
the files it generates (the export's ``uniforms.json`` names it)."""

__version__ = "0.1.0"
