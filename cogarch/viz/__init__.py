"""Seeing a run: the live meshcat viewer, the offline replay page and the plots.

The only package that imports meshcat and matplotlib; the core never imports it, and
nothing here imports ``cogarch.bench``. Modules, lower first:

- ``ids``: meshcat object ids made name-based (nothing about the host, the same every run);
- ``frame``: a frame, what is shown at one moment, from the agent's snapshot and the body;
- ``scene``: what is drawn of a frame (geometry once, then a state per frame);
- ``offline``: meshcat's scene tree kept in memory and written as one page;
- ``transport``: meshcat commands sent to its server without waiting for each answer;
- ``meshcat_server``: the server process (meshcat's, its web port bound to one address);
- ``server``: starting, checking and stopping that process by its pid;
- ``signals``: SIGTERM/SIGHUP as a clean exit for library code that serves;
- ``live``: the viewer observer and ``live_viewer``; ``replay``: the recording observer,
  ``replay.html`` and ``cogarch replay``'s server (``recording_upgrade`` reads a
  recording of an older checkpoint); ``plots``: ``curve.png``, ``paths.png`` and
  ``map.png``; ``paths``: the first and last iterations' paths, for ``paths.png``;
  ``outputs``: the observers that write a run's pictures; ``sensitivity``.
"""
