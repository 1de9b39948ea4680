"""Experiments over many runs: sweep files and their designs, run on Dask (``cogarch sweep``).

Modules: ``design`` (the sweep file and its points, each checked before anything runs),
``cluster`` (the Dask cluster: local on loopback, or one by address), ``sweep`` (one Dask
task per run, on a client), ``observing`` (the agent file's observers in those runs),
``results`` (``results.csv``), ``command`` (what ``cogarch sweep`` does); the plot is
``cogarch.viz.sensitivity``.
"""
