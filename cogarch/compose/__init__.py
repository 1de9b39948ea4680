"""From an agent file to a run: the file read and resolved (``extends``), the level stack and
the sensors checked against what they declare, the parts built, the run folder, signals and
one ``cogarch run`` session."""
