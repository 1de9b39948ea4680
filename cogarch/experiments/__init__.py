"""Experiments over many runs: sweep files and their designs, run on Dask (``cogarch sweep``).

Modules: ``design`` (the sweep file and its points, each checked before anything runs),
``sweep`` (one Dask task per run, on a client), ``results`` (``results.csv``), ``command``
(what ``cogarch sweep`` does); the plot is ``cogarch.viz.sensitivity``.
"""
