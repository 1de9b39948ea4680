"""The thesis's mechanisms: the prototype map, the evaluation, the exploration noise, the
random optimisation and the advantage gain (the rules that grow and shrink maps are in
``cogarch.rules``, on the same floor)."""
