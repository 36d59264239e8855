"""scmpaper: simple cell mapping for multi-objective feedback control design.

A reproducible companion to Hernández, Naranjani, Sardahi, Liang, Schütze and Sun,
"Simple cell mapping method for multi-objective optimal feedback control design",
Int. J. Dynam. Control 1:231-238 (2013).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("scmpaper")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
