"""The published results: every figure the docs publish, measured by one command and rendered
into the Markdown between markers, so that no figure is typed by hand and none can go stale
silently. Three jobs, a module each: what a result is and whether its record is stale
(:mod:`.freshness`, with the code digests of :mod:`.code`), the catalogue of producers
(:mod:`.catalogue`) and the blocks (:mod:`.markdown`). This package's names are theirs."""

from evohw.host.lab.results.markdown import *      # noqa: F401,F403
from evohw.host.lab.results.catalogue import *   # noqa: F401,F403
from evohw.host.lab.results.freshness import *   # noqa: F401,F403
