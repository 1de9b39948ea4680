"""Sending meshcat commands to its server over ZeroMQ without waiting for each answer."""

from __future__ import annotations

from typing import Any

import umsgpack
import zmq

from cogarch.viz.ids import anonymise_ids

__all__ = ["PipelinedWindow"]


class PipelinedWindow:
    """A meshcat window that does not wait for each reply: commands go out back to back.

    meshcat's own window waits for the server's answer to every command (about
    0.4 ms each); a DEALER socket lets a whole publish go out at once, and the
    answers are collected later. Past ``max_pending`` unanswered commands it
    waits (at most ``timeout`` seconds), so a slow server cannot pile up memory.
    """

    def __init__(self, zmq_url: str, timeout: float, max_pending: int = 2000) -> None:
        self.socket: zmq.Socket[bytes] = zmq.Context.instance().socket(zmq.DEALER)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.connect(zmq_url)
        self.timeout_ms = int(timeout * 1000)
        self.max_pending = max_pending
        self.pending = 0

    def send(self, command: Any) -> None:
        """Send one meshcat command without waiting for its answer (object ids anonymised)."""
        data = command.lower()
        if data["type"] == "set_object":
            anonymise_ids(data)
        frames = [b"", data["type"].encode(), data["path"].encode(), umsgpack.packb(data)]
        self.socket.send_multipart(frames)
        self.pending += 1
        if self.pending >= self.max_pending:
            self.drain(self.max_pending // 2)

    def drain(self, down_to: int = 0, wait: bool = True) -> None:
        """Collect answers until ``down_to`` are pending; without ``wait`` only those arrived."""
        while self.pending > down_to:
            if not self.socket.poll(self.timeout_ms if wait else 0):
                if wait:
                    late = f"no answer from the meshcat server in {self.timeout_ms} ms"
                    raise zmq.ZMQError(msg=late)
                return
            self.socket.recv_multipart()
            self.pending -= 1

    def close(self) -> None:
        """Close the socket (pending answers are dropped)."""
        self.socket.close(linger=0)
