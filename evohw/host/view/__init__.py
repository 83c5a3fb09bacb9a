"""``evohw view``: the thesis' PC program as a local web page (docs/viewer.md).

The page shows a run directory: the ball on the curved beam (or the pendulum) replayed state by
state, the lookup table or the evolved circuit's active cone, fitness vs generation, and the
run's configuration and summary; it follows a run that is still going. One job per module:

* :mod:`evohw.host.view.rundir` - what a directory holds (which kind of run, its sub-runs);
* :mod:`evohw.host.view.curve` - the fitness curve downsampled in numpy, every step of best kept;
* :mod:`evohw.host.view.geometry` - how the beam and the pendulum are drawn to scale;
* :mod:`evohw.host.view.motion` - the motions to replay (the replay, or a table's traces), checked;
* :mod:`evohw.host.view.circuit` - a virtual FPGA's active cone and equivalent table;
* :mod:`evohw.host.view.page` - the page data (JSON) of a run directory;
* :mod:`evohw.host.view.live_beam` - the ``live_beam.jsonl`` contract of a board's beam states;
* :mod:`evohw.host.view.follow`, :mod:`evohw.host.view.server`, :mod:`evohw.host.view.live` - the
  local server (aiohttp) and its server-sent events;
* :mod:`evohw.host.view.template`, :mod:`evohw.host.view.html` - the page itself (``static/``),
  served or written as one self-contained file;
* :mod:`evohw.host.view.gif` - an animated GIF of a motion (matplotlib + Pillow);
* :mod:`evohw.host.view.browser` - the system Chromium (screenshots, the benchmark, the tests).
"""
