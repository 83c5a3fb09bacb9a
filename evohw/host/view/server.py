"""The local web server of ``evohw view`` (aiohttp), on 127.0.0.1 only.

Routes (``run`` is a directory relative to the served root, ``""`` for the root itself; nothing
outside the root is served):

* ``GET /`` - the page (:func:`evohw.host.view.template.render`);
* ``GET /static/NAME`` - its scripts and style;
* ``GET /api/run?run=`` - the page data (:func:`evohw.host.view.page.load_run`), motions without
  their columns; re-read when the directory changed; ``422 {"error": message}`` when the run cannot
  be shown;
* ``GET /api/motion?run=&k=`` - motion ``k``'s columns (``{"columns": ...}``);
* ``GET /api/events?run=`` - server-sent events of :class:`evohw.host.view.follow.Follower`.

Every answer is ``403`` to a request whose ``Host`` is not a loopback name (``localhost``,
``127.0.0.1``, ``[::1]``, any port: a page of another site that rebinds its name to 127.0.0.1
is refused); ``400`` for a ``run`` that is no directory name; ``403`` for a run holding a link
out of the served directory or a file that is not a regular file (only regular files inside it
are read).

:class:`ViewServer` runs it in a background thread with its own event loop.
"""

import asyncio
import json
import os
import stat
import threading
from pathlib import Path

from aiohttp import web

from evohw.host.records.record import RunFileError
from evohw.host.view.follow import Follower, directory_signature
from evohw.host.view.page import curve_reader, load_run
from evohw.host.view.template import render, static_file, static_names

__all__ = ["make_app", "ViewServer", "HOST", "LOOPBACK_NAMES", "unsafe_entry"]

HOST = "127.0.0.1"
_HEARTBEAT_S = 15
_TYPES = {".js": "text/javascript", ".css": "text/css"}


class _State:
    """What the app keeps per served root: loaded runs (by directory signature) and followers."""

    def __init__(self, root):
        self.root = Path(root).resolve()
        self.loaded = {}                      # path -> (signature, LoadedRun)
        self.followers = {}
        self.lock = asyncio.Lock()

    def resolve(self, request):
        """The run directory a request names: HTTPBadRequest for a name that is no path (a
        NUL byte, too long), HTTPNotFound outside the root, HTTPForbidden when it holds a
        link out of the root or a file that is not a regular file."""
        rel = request.query.get("run", "")
        try:
            path = (self.root / rel).resolve()
            path.is_dir()                     # (the name too long for the system: OSError)
        except (ValueError, OSError) as exc:
            raise _http(web.HTTPBadRequest, f"run={rel!r} is not a directory name: "
                                            f"{exc}") from None
        if path != self.root and self.root not in path.parents:
            raise _http(web.HTTPNotFound, f"{rel!r} is outside the served directory "
                                          f"{self.root}")
        problem = unsafe_entry(path, self.root)
        if problem is not None:
            raise _http(web.HTTPForbidden, problem)
        return path

    async def run(self, path):
        """The :class:`evohw.host.view.page.LoadedRun` of ``path``, read again when it changed. A
        read that fails while the directory is being written (a log line half appended) is
        tried again, twice; a failure on an unchanged directory is the answer."""
        async with self.lock:                 # one load at a time: loads are CPU-bound
            for attempt in range(3):
                signature = directory_signature(path)
                cached = self.loaded.get(path)
                if cached and cached[0] == signature:
                    return cached[1]
                try:
                    loaded = await asyncio.get_running_loop().run_in_executor(None, load_run,
                                                                              path)
                except RunFileError:
                    if attempt == 2 or directory_signature(path) == signature:
                        raise
                    await asyncio.sleep(0.2)
                    continue
                self.loaded[path] = (signature, loaded)
                return loaded


STATE = web.AppKey("state", _State)
HOSTS = web.AppKey("hosts", frozenset)

#: The names a page served here may be reached by (with any port): a page of another site
#: that rebinds its own name to 127.0.0.1 sends its name instead, and is refused.
LOOPBACK_NAMES = ("localhost", "127.0.0.1", "[::1]")
#: How deep below a served run the check for links out of it looks (its runs' files).
_CHECK_DEPTH = 3


def _http(kind, message):
    return kind(text=_dumps(dict(error=message)), content_type="application/json")


def unsafe_entry(path, root, depth=_CHECK_DEPTH):
    """Why the viewer may not read the directory ``path`` (served from ``root``), or None: it
    reads only regular files and folders, and a symbolic link only when it stays inside
    ``root`` (a link to a file elsewhere would serve that file; a FIFO would hang a read)."""
    todo = [(path, 0)]
    while todo:
        directory, level = todo.pop()
        try:
            entries = list(os.scandir(directory))
        except OSError:
            continue
        for entry in entries:
            problem = _entry_problem(entry, root)
            if problem is not None:
                return problem
            if level < depth and entry.is_dir(follow_symlinks=False):
                todo.append((entry.path, level + 1))
    return None


def _entry_problem(entry, root):
    try:
        if entry.is_symlink():
            target = Path(os.path.realpath(entry.path))
            if target != root and root not in target.parents:
                return f"{entry.path}: a link to {target}, outside the served directory"
            return None if target.is_dir() or target.is_file() else \
                f"{entry.path}: a link to something that is not a regular file"
        mode = entry.stat(follow_symlinks=False).st_mode
    except OSError:                           # removed while we looked
        return None
    if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        return f"{entry.path}: not a regular file"
    return None


def _host_name(host):
    """The name of a Host header without its port (``[::1]:8000`` -> ``[::1]``)."""
    if host.startswith("["):
        return host[:host.find("]") + 1] if "]" in host else host
    return host.rsplit(":", 1)[0] if host.count(":") == 1 else host


@web.middleware
async def _loopback_only(request, handler):
    """Refuse a request whose Host header is not a loopback name (DNS rebinding)."""
    host = request.headers.get("Host", "")
    if _host_name(host).lower() not in request.app[HOSTS]:
        return _error(403, f"Host {host!r}: this server answers only to "
                           f"{', '.join(sorted(request.app[HOSTS]))}")
    return await handler(request)


def _error(status, message):
    return web.json_response(dict(error=message), status=status)


async def _page(request):
    return web.Response(text=render(), content_type="text/html", charset="utf-8",
                        headers={"Cache-Control": "no-store"})


async def _static(request):
    name = request.match_info["name"]
    if name not in static_names():
        raise web.HTTPNotFound()
    return web.Response(text=static_file(name), content_type=_TYPES[Path(name).suffix],
                        charset="utf-8", headers={"Cache-Control": "no-store"})


async def _no_icon(request):
    return web.Response(status=204)


async def _run(request):
    state = request.app[STATE]
    path = state.resolve(request)
    try:
        loaded = await state.run(path)
    except (RunFileError, OSError) as exc:
        return _error(422, str(exc))
    return web.json_response(loaded.page(), dumps=_dumps)


async def _motion(request):
    state = request.app[STATE]
    path = state.resolve(request)
    try:
        k = int(request.query.get("k", "0"))
        loaded = await state.run(path)
        return web.json_response(dict(columns=loaded.motion(k)), dumps=_dumps)
    except (ValueError, IndexError):
        return _error(404, f"no motion {request.query.get('k')!r} in {path}")
    except (RunFileError, OSError) as exc:
        return _error(422, str(exc))


def _dumps(obj):
    return json.dumps(obj, separators=(",", ":"))


async def _events(request):
    state = request.app[STATE]
    path = state.resolve(request)
    follower = state.followers.get(path)
    if follower is None:
        try:
            reader = await asyncio.get_running_loop().run_in_executor(None, curve_reader, path)
        except (RunFileError, OSError):
            reader = None                    # the page already shows why; follow the rest
        # Start from what the page was given, so a long log is not read again at once.
        signature, loaded = state.loaded.get(path, (None, None))
        follower = state.followers[path] = Follower(
            path, reader, signature=signature,
            curve=None if loaded is None else loaded.data.get("curve"))
    response = web.StreamResponse(headers={"Content-Type": "text/event-stream",
                                           "Cache-Control": "no-store"})
    queue = follower.subscribe()
    try:
        await response.prepare(request)
        await response.write(b": evohw view\n\n")
        while True:
            try:
                event, data = await asyncio.wait_for(queue.get(), _HEARTBEAT_S)
            except TimeoutError:
                await response.write(b": heartbeat\n\n")
                continue
            if event is None:                 # the server is stopping
                break
            await response.write(f"event: {event}\ndata: {_dumps(data)}\n\n".encode())
    except (ConnectionResetError, asyncio.CancelledError):
        pass                                  # the page went away, or the server stops
    finally:
        follower.unsubscribe(queue)
    return response


async def _close_followers(app):
    for follower in app[STATE].followers.values():
        follower.close()


def make_app(root, host=HOST):
    """The aiohttp application serving the run directory ``root`` (and the runs under it) on
    ``host``, to requests that name a loopback host (or ``host``)."""
    app = web.Application(middlewares=[_loopback_only])
    app[STATE] = _State(root)
    app[HOSTS] = frozenset({*LOOPBACK_NAMES, _host_name(host).lower()})
    app.router.add_get("/", _page)
    app.router.add_get("/static/{name}", _static)
    app.router.add_get("/favicon.ico", _no_icon)
    app.router.add_get("/api/run", _run)
    app.router.add_get("/api/motion", _motion)
    app.router.add_get("/api/events", _events)
    app.on_shutdown.append(_close_followers)
    return app


class ViewServer:
    """The server in a background thread. :meth:`start` returns the page's URL once the server
    listens; :meth:`stop` ends it (and the followers, and every open event stream).

    ``preloaded``: ``(signature, LoadedRun)`` of the root already read (the signature taken
    before the read), so that the first page does not read a long log a second time.
    """

    def __init__(self, root, port=0, host=HOST, *, preloaded=None):
        self.root, self.port, self.host = Path(root), port, host
        self.preloaded = preloaded
        self._thread = self._loop = self._error = None
        self._ready = threading.Event()

    @property
    def url(self):
        return f"http://{self.host}:{self.port}/"

    def start(self):
        self._thread = threading.Thread(target=self._main, name="evohw-view", daemon=True)
        self._thread.start()
        self._ready.wait()
        if self._error is not None:
            raise self._error
        return self.url

    def _main(self):
        loop = self._loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        app = make_app(self.root, self.host)
        if self.preloaded is not None:
            state = app[STATE]
            state.loaded[state.root] = self.preloaded
        runner = web.AppRunner(app, access_log=None, shutdown_timeout=1.0)
        try:
            loop.run_until_complete(runner.setup())
            site = web.TCPSite(runner, self.host, self.port)
            loop.run_until_complete(site.start())
            self.port = runner.addresses[0][1]
        except OSError as exc:
            self._error = OSError(f"evohw view: cannot listen on {self.host}:{self.port}: "
                                  f"{exc.strerror or exc}")
            self._ready.set()
            loop.close()
            return
        self._ready.set()
        try:
            loop.run_forever()
        finally:
            loop.run_until_complete(runner.cleanup())
            # what is left (a follower's poll, a cancelled event stream) ends before the loop
            pending = asyncio.all_tasks(loop)
            for task in pending:
                task.cancel()
            loop.run_until_complete(asyncio.gather(*pending, return_exceptions=True))
            loop.close()

    def stop(self):
        if self._loop is not None and self._thread is not None and self._thread.is_alive():
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join(10)

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.stop()
