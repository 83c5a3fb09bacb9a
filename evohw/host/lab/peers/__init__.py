"""Peers of the hardware GA on the same plant, each through its own library (docs/peers.md):
DEAP, pycma and neat-python, run as runners of ``evohw sweep``. Every peer's individual becomes
a 570-cell table and is scored by :class:`evohw.host.tasks.Ch9Task`, so evaluations are counted
the same way for every method. The libraries are the ``peers`` extra."""
