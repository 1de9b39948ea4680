"""Checkpoints of a run: capture, write atomically, check and restore (docs/checkpoints.md).

``fields`` reads state trees with checks; ``files`` writes and checks a checkpoint
folder; ``capture`` turns a runner into files and back; ``resume`` continues a run.
"""
