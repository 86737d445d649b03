"""Byte streams a protocol link runs over: a TCP socket, a serial port (pyserial), or the
master end of a pseudo-terminal (the emulator's ``--pty``). Chosen by URL:
``tcp://HOST:PORT`` or ``serial:///dev/ttyACM0?baud=921600``.
"""

from __future__ import annotations

import contextlib
import os
import select
import socket
import urllib.parse
from typing import Protocol

import serial

__all__ = ["ByteStream", "FdStream", "SerialStream", "SocketStream", "open_stream"]

DEFAULT_BAUD = 921_600
"""The rate docs/protocol.md budgets for: 500 Hz of feedback uses 38% of it."""


class ByteStream(Protocol):
    def read_some(self) -> bytes | None:
        """Whatever has arrived, waiting briefly: b"" when nothing has, None once it ended."""
        ...

    def write(self, data: bytes) -> None: ...

    def close(self) -> None: ...


class SocketStream:
    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock

    def read_some(self) -> bytes | None:
        try:
            data = self.sock.recv(4096)
        except OSError:
            return None
        return data or None

    def write(self, data: bytes) -> None:
        self.sock.sendall(data)

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self.sock.shutdown(socket.SHUT_RDWR)
        self.sock.close()


class SerialStream:
    def __init__(self, port: serial.Serial) -> None:
        self.port = port
        self._closed = False

    def read_some(self) -> bytes | None:
        if self._closed:
            return None
        try:
            first = bytes(self.port.read(1))  # waits up to the port's timeout
            return first + bytes(self.port.read(self.port.in_waiting)) if first else b""
        except (serial.SerialException, OSError, TypeError):
            return None

    def write(self, data: bytes) -> None:
        try:
            self.port.write(data)
        except serial.SerialException as exc:
            raise OSError(str(exc)) from None

    def close(self) -> None:
        self._closed = True
        self.port.close()


class FdStream:
    """A raw file descriptor (a pty master); ``owned=False`` leaves the fd open on close."""

    def __init__(self, fd: int, *, owned: bool = True) -> None:
        self.fd = fd
        self.owned = owned
        self._closed = False

    def read_some(self) -> bytes | None:
        if self._closed:
            return None
        try:
            ready, _, _ = select.select([self.fd], [], [], 0.1)
            return os.read(self.fd, 4096) if ready else b""
        except (OSError, ValueError):
            return None

    def write(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            written = os.write(self.fd, view)
            view = view[written:]

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            if self.owned:
                with contextlib.suppress(OSError):
                    os.close(self.fd)


def open_stream(url: str) -> ByteStream:
    """Connect to ``tcp://HOST:PORT`` or open ``serial:///dev/X?baud=N``."""
    where = urllib.parse.urlsplit(url)
    if where.scheme == "tcp" and where.hostname and where.port:
        sock = socket.create_connection((where.hostname, where.port), timeout=1.0)
        sock.settimeout(None)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        return SocketStream(sock)
    if where.scheme == "serial" and where.path:
        query = urllib.parse.parse_qs(where.query)
        baud = int(query.get("baud", [str(DEFAULT_BAUD)])[0])
        return SerialStream(serial.Serial(where.path, baudrate=baud, timeout=0.05))
    raise ValueError(f"robot {url!r}: expected tcp://HOST:PORT or serial:///dev/X?baud=N")
