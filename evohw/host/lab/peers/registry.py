"""Every peer, registered (importing this module imports the peer modules, not their
libraries): :data:`PEERS`, :func:`run_peer`, :func:`sweep_runner`."""

from evohw.host.lab.peers import (  # noqa: F401 (they register)
    cma_peers,
    deap_peers,
    gp_peer,
    neat_peer,
    random_linear,
)
from evohw.host.lab.peers.common import PEERS, check_options, run_peer, sweep_runner

__all__ = ["PEERS", "check_options", "run_peer", "sweep_runner"]
