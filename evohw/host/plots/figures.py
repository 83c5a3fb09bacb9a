"""What every plot module shares: matplotlib without a screen, and saving a figure to a file."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")                 # files only: no display is needed or assumed
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

__all__ = ["plt", "save"]


def save(fig, path):
    """Write ``fig`` to ``path`` (PNG, 120 dpi, tight), close it and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path
