"""``evohw view RUN_DIR --html OUT``: the page of a run as one self-contained HTML file (its
scripts, style and data inline, every motion included), to open without a server or network."""

from pathlib import Path

from evohw.host.view.page import load_run
from evohw.host.view.template import render

__all__ = ["write_html"]


def write_html(run_dir, out):
    """Write the page of ``run_dir`` to ``out``; returns ``(path, bytes written)``."""
    text = render(data=load_run(run_dir).page(embed=True))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out)
    return out, len(text.encode("utf-8"))
