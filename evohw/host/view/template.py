"""The page's HTML: ``static/page.html`` with its style, scripts and data put in, either as links
to the server's ``static/`` files or inline (one self-contained file that works offline)."""

import json
from importlib import resources

__all__ = ["SCRIPTS", "STYLES", "static_file", "static_names", "render"]

#: The page's scripts, in the order they load (util first, main last).
SCRIPTS = ("util.js", "chart.js", "beam.js", "pendulum.js", "table.js", "circuit.js",
           "player.js", "main.js")
STYLES = ("view.css",)
_TEMPLATE = "page.html"


def static_names():
    """The files the server may hand out under ``static/``."""
    return (*SCRIPTS, *STYLES)


def static_file(name):
    """The text of one of the page's static files (package data of :mod:`evohw.host.view`)."""
    if name not in (*static_names(), _TEMPLATE):
        raise KeyError(name)
    return resources.files("evohw.host.view").joinpath("static", name).read_text(encoding="utf-8")


def _script_json(obj):
    """JSON that is safe inside a ``<script>`` element: every ``<`` (it can only stand in a
    string) is written ``\\u003c``, so no ``</script>`` or ``<!--`` can end the element."""
    return json.dumps(obj, separators=(",", ":")).replace("<", "\\u003c")


def render(*, data=None):
    """The page. With ``data`` (page data, motions embedded) everything is inline: one file
    that needs nothing else. Without, it links ``static/*`` and loads its data from the server's
    ``api/`` (the run is named in the page's ``?run=`` query)."""
    page = static_file(_TEMPLATE)
    if data is None:
        style = "\n".join(f'<link rel="stylesheet" href="static/{n}">' for n in STYLES)
        scripts = "\n".join(f'<script src="static/{n}"></script>' for n in SCRIPTS)
        data_tag = ""
    else:
        style = "\n".join(f"<style>\n{static_file(n)}</style>" for n in STYLES)
        scripts = "\n".join(f"<script>\n{static_file(n)}</script>" for n in SCRIPTS)
        data_tag = f'<script id="evohw-data" type="application/json">{_script_json(data)}</script>'
    return (page.replace("<!--STYLE-->", style).replace("<!--SCRIPTS-->", scripts)
            .replace("<!--DATA-->", data_tag))
