"""``python -m evohw``: the command line, as the ``evohw`` script runs it."""

from evohw.host.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
