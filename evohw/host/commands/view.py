"""`evohw view`: a run directory as a local web page (live while the run goes), a
self-contained HTML file, an animated GIF or a screenshot."""

import os
import sys
import webbrowser

from evohw.host.commands.options import positive
from evohw.host.records.interrupts import stop_requests
from evohw.host.records.record import check_export_target
from evohw.host.view.browser import screenshot
from evohw.host.view.gif import write_gif
from evohw.host.view.html import write_html
from evohw.host.view.live import open_view

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("run_dir", metavar="RUN_DIR",
                        help="a run directory: evolve, experiment, lut (single run or set), "
                             "board")
    parser.add_argument("--port", type=int, default=0,
                        help="port on 127.0.0.1 (default: a free one)")
    parser.add_argument("--no-browser", action="store_true",
                        help="only print the page's URL, do not open a browser")
    parser.add_argument("--html", metavar="OUT",
                        help="write the page as one self-contained HTML file instead of "
                             "serving it")
    parser.add_argument("--gif", metavar="OUT",
                        help="write an animated GIF of the run's motion instead of serving it")
    parser.add_argument("--screenshot", metavar="OUT",
                        help="write a PNG of the page as the system Chromium draws it")
    gif = parser.add_argument_group("--gif options")
    gif.add_argument("--motion", type=int, metavar="K",
                     help="which motion (0 = the first; default: the longest)")
    gif.add_argument("--start-ms", type=float, default=0, metavar="MS",
                     help="simulated time of the first frame")
    gif.add_argument("--speed", type=float, metavar="X",
                     help="times real time (default: 1, 2, 5, 10, ... so the motion fits in "
                          "10 s)")
    gif.add_argument("--fps", type=positive, default=20, help="frames per second")
    gif.add_argument("--duration", type=float, metavar="S",
                     help="seconds of GIF (default: the motion, at most 10 s)")
    shot = parser.add_argument_group("--screenshot options")
    shot.add_argument("--ms", type=float, metavar="MS",
                      help="show the motion at this simulated time (default: its start)")
    shot.add_argument("--panels", metavar="NAMES",
                      help="only these panels, comma-separated: motion, table, evolution, "
                           "circuit, runs, files (default: the whole page)")


def _graphical():
    """A browser can be opened: not a Linux console without a display."""
    return sys.platform != "linux" or bool(os.environ.get("DISPLAY")
                                           or os.environ.get("WAYLAND_DISPLAY"))


def run(args):
    for option in ("html", "gif", "screenshot"):
        check_export_target(args.run_dir, getattr(args, option), f"--{option}")
    if args.html:
        path, size = write_html(args.run_dir, args.html)
        print(f"wrote {path} ({size / 1e6:.1f} MB)")
        return 0
    if args.gif:
        info = write_gif(args.run_dir, args.gif, motion=args.motion, start_ms=args.start_ms,
                         speed=args.speed, fps=args.fps, duration_s=args.duration)
        print(f"wrote {info['path']}: {info['frames']} frames at {info['fps']} frames/s, "
              f"{info['speed']:g}x real time, {info['motion']} ({info['bytes'] / 1e3:.0f} kB)")
        return 0
    if args.screenshot:
        panels = [p.strip() for p in args.panels.split(",")] if args.panels else None
        path = screenshot(args.run_dir, args.screenshot, ms=args.ms, panels=panels)
        print(f"wrote {path}")
        return 0
    url, stop = open_view(args.run_dir, port=args.port)   # a bad run fails here, clearly
    # From here on Ctrl-C or SIGTERM close the page cleanly (exit 0: that is how it ends), with
    # handlers of its own, so that a SIGINT ignored by whatever started it is not inherited.
    with stop_requests() as requested:
        try:
            print(f"evohw view: {url}  (Ctrl-C to stop)", flush=True)
            if not args.no_browser and _graphical():
                webbrowser.open(url)
            while not requested.wait(0.5):
                pass
        except KeyboardInterrupt:
            pass
        finally:
            stop()
    return 0
