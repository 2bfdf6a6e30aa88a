"""lfdnav: learning-from-demonstration navigation (Python bindings)."""
from ._lfdnav import __version__

__all__ = ["__version__"]
