"""The host's end of the serial link to a board: packets over pyserial.

A real board is a serial device (``/dev/ttyUSB0``); the simulated one a TCP socket
(``socket://127.0.0.1:PORT``); unit tests use ``loop://``. Everything goes through
``serial.serial_for_url``, so the same code drives all three.
"""

import time
from urllib.parse import urlsplit

import serial

from evohw.params.board import BAUD, command
from evohw.sim.board.packets import encode, report_parser

__all__ = ["BoardLink", "BoardTimeout", "check_port"]


class BoardTimeout(TimeoutError):
    """The board did not answer in time."""


def check_port(url):
    """Refuse a network URL (``socket://HOST:PORT``, ``rfc2217://...``) without a host or with
    a port number out of 1..65535, naming it (pyserial's own message for a bad port is
    garbled: "'debug|info|warning|error'"). Device paths and other URLs are pyserial's."""
    if "://" not in url or url.startswith("loop://"):
        return url
    parts = urlsplit(url)
    if not parts.netloc:
        return url
    try:
        port = parts.port
    except ValueError:
        port = -1
    if port is None and (":" not in parts.netloc or not parts.netloc.rpartition(":")[2]):
        raise ValueError(f"--port {url}: no port number ({parts.scheme}://HOST:PORT)")
    if port is None or not 1 <= port <= 65535:
        raise ValueError(f"--port {url}: the port number must be 1..65535, got "
                         f"{parts.netloc.rpartition(':')[2]}")
    if not parts.hostname:
        raise ValueError(f"--port {url}: no host name ({parts.scheme}://HOST:PORT)")
    return url


class BoardLink:
    """Sends commands and receives reports.

    Parameters
    ----------
    url : str
        A device path or a pyserial URL.
    baud : int
    """

    def __init__(self, url, baud=BAUD):
        check_port(url)
        try:
            self.port = serial.serial_for_url(url, baudrate=baud, timeout=0.05)
        except (serial.SerialException, ValueError) as exc:
            raise OSError(f"cannot open the board at {url!r}: {exc}") from None
        self.url = url
        self.parser = report_parser()
        self._queue = []

    def close(self):
        self.port.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def bad_packets(self):
        """Malformed packets received from the board (discarded)."""
        return self.parser.bad_packets

    def send(self, name, echo=b"", **fields):
        """Send the command ``name`` (:data:`evohw.params.board.COMMANDS`) with its fields."""
        self.write(encode(command(name), echo, **fields))

    def write(self, data):
        """Send raw bytes (the tests send malformed ones)."""
        self.port.write(data)
        self.port.flush()

    def poll(self):
        """The reports received so far (a list, maybe empty; waits at most 50 ms)."""
        data = self.port.read(max(1, self.port.in_waiting))
        packets, self._queue = self._queue + self.parser.feed(data), []
        return packets

    def wait_for(self, name, timeout, on_other=None):
        """The next report named ``name``; reports of other names received meanwhile go to
        ``on_other`` (or are kept for :meth:`poll`). BoardTimeout after ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        kept = []
        while True:
            packets = self.poll()
            for k, packet in enumerate(packets):
                if packet.name == name:
                    self._queue = kept + packets[k + 1:] + self._queue
                    return packet
                if on_other is not None:
                    on_other(packet)
                else:
                    kept.append(packet)
            if time.monotonic() > deadline:
                self._queue = kept + self._queue
                raise BoardTimeout(f"{self.url}: no {name!r} report within {timeout:g} s")
