"""Seeing a run: the live meshcat viewer, the offline replay page and the plots.

The only package that imports meshcat and matplotlib; the core never imports it.
Modules: ``scene`` (what is drawn), ``live`` (the viewer observer and its server),
``replay`` (the recording observer and ``replay.html``), ``plots`` (``curve.png``,
``map.png``), ``outputs`` (the observer writing a run's pictures), ``meshcat_server``
(meshcat's server bound to one address, 127.0.0.1 by default).
"""
