"""Checkpoints of a run: capture, write atomically, check and restore (docs/checkpoints.md).

``fields`` reads state trees with checks; ``files`` writes and checks a checkpoint
folder, and ``arrays`` its ``.npz`` archives; ``capture`` turns a runner into files and
back; ``fit`` holds a checkpoint to its run folder and the installed plugins;
``resume`` continues a run.
"""
