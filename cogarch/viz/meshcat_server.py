"""meshcat's ZeroMQ + web server, with its web port bound to one address (127.0.0.1 by default).

meshcat's own ``zmqserver`` calls ``app.listen(port)``, which listens on every
interface. This module runs the same bridge but listens on ``--host`` only, and
keeps the ZeroMQ command socket on 127.0.0.1 whatever the host: only the run
talks to it. Run as ``python -m cogarch.viz.meshcat_server [--host ADDRESS]``; it
prints ``zmq_url=...`` and ``web_url=...`` as meshcat's does.
"""

from __future__ import annotations

import argparse
from typing import Any

import tornado.web
from meshcat.servers.zmqserver import ZMQWebSocketBridge

from cogarch.viz.server import LOOPBACK

__all__ = ["BoundBridge", "url_host", "main"]


def url_host(host: str) -> str:
    """``host`` as it goes into a URL (an IPv6 address in brackets)."""
    return f"[{host}]" if ":" in host and not host.startswith("[") else host


class BoundBridge(ZMQWebSocketBridge):
    """meshcat's bridge whose web server listens on ``web_host`` only."""

    def __init__(self, web_host: str = LOOPBACK, **kwargs: Any) -> None:
        self.web_host = web_host
        super().__init__(host=LOOPBACK, **kwargs)
        self.web_url = f"http://{url_host(web_host)}:{self.fileserver_port}/static/"

    def make_app(self) -> tornado.web.Application:
        app = super().make_app()
        listen = app.listen

        def bound_listen(port: int, **kwargs: Any) -> Any:
            return listen(port, address=self.web_host, **kwargs)

        app.listen = bound_listen  # type: ignore[method-assign]
        return app


def main(argv: list[str] | None = None) -> None:
    """Start the bridge, print its two URLs, serve until killed."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--host", default=LOOPBACK, help="address the web server listens on")
    args = parser.parse_args(argv)
    bridge = BoundBridge(web_host=args.host)
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url={bridge.web_url}")
    bridge.run()


if __name__ == "__main__":
    main()
