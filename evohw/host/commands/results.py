"""`evohw results` (`make results`): measure the figures the docs publish, write their records
under docs/results/ and regenerate every marked table of README.md and docs/*.md."""

import json
import time

from evohw.host.engines.run_options import RUN_OPTIONS
from evohw.host.lab.results import (
    QUICK,
    RESULTS,
    Context,
    block_states,
    duration,
    is_fresh,
    read_record,
    refuse_a_dirty_tree,
    render,
    rewrite_blocks,
    staleness,
    start_of_measurement,
    write_record,
)
from evohw.host.records.terminal import console as terminal_console

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help="results to measure (default: the quick set; --full: all); a "
                             "result whose code and parameters are as it was measured with is "
                             "kept: " + ", ".join(RESULTS))
    parser.add_argument("--full", action="store_true",
                        help="every result the docs cite (hours); resumable: what it has "
                             "measured is current, so a rerun keeps it")
    parser.add_argument("--force", action="store_true",
                        help="measure even the results whose records are fresh")
    parser.add_argument("--render-only", action="store_true",
                        help="measure nothing: re-render the marked tables from the records")
    parser.add_argument("--list", action="store_true",
                        help="list the results, their commands and whether each is quick")
    parser.add_argument("--check", action="store_true",
                        help="measure nothing: list every marked block with its state (stale "
                             "or current, marked or not); exit 1 when a block's statement is "
                             "false (stale but not marked, marked but current, stale in the "
                             "README, edited by hand)")
    parser.add_argument("--json", action="store_true",
                        help="with --check: one JSON object a block, {block, doc, stale, "
                             "marked, why}")
    RUN_OPTIONS["jobs"].add_to(parser, help="processes for the experiments and studies",
                               default=1)
    parser.add_argument("--backend", choices=("local", "dask"), default="local",
                        help="the sweep backend of the experiments (docs/sweeps.md)")
    parser.add_argument("--address", help="the dask scheduler for --backend dask")
    parser.add_argument("--work", default="runs/results",
                        help="where the producers keep their runs (a folder per commit)")


def run(args):
    from evohw.host.records.files import provenance

    unknown = [n for n in args.names if n not in RESULTS]
    if unknown:
        raise ValueError(f"unknown result(s): {', '.join(unknown)}; known: "
                         f"{', '.join(RESULTS)}")
    if args.json and not args.check:
        raise ValueError("--json goes with --check")
    if args.check:
        return _check(args)
    console = terminal_console(soft_wrap=True)
    if args.list:
        for name, r in RESULTS.items():
            console.print(f"{name:<30} {'quick' if r.quick else 'full ':<6} {r.command}",
                          highlight=False)
        return 0
    names = [] if args.render_only else (args.names or (list(RESULTS) if args.full else QUICK))
    if names:
        refuse_a_dirty_tree()
    commit = ((provenance()[1] or {}).get("commit")) or "no-commit"
    # (the producers' work folder is of the commit the run starts at)
    context = Context(f"{args.work}/{commit[:12]}", jobs=args.jobs, backend=args.backend,
                      address=args.address, console=console, force=args.force)
    t_all, changed = time.perf_counter(), []
    for i, name in enumerate(names, 1):
        result = RESULTS[name]
        head = f"[{i}/{len(names)}] {name}: {result.command}"
        if not args.force and is_fresh(result, read_record(name)):
            console.print(f"{head}: current (its code and parameters are as measured), kept",
                          highlight=False)
            continue
        console.print(f"{head} ...", highlight=False)
        started, t0 = start_of_measurement(result), time.perf_counter()
        produced = result.produce(context)
        seconds = time.perf_counter() - t0
        path = write_record(result, produced, seconds, started=started)
        # the table at once, so a long run shows its figures as they come
        console.print(render(read_record(name)), highlight=False, markup=False)
        console.print(f"  {seconds:.1f} s, wrote {path}", highlight=False)
        # each result's tables are rewritten as soon as it is recorded: an interrupted
        # --full run leaves the docs consistent with every record it made
        changed += rewrite_blocks(names=[name])
    changed += rewrite_blocks()
    changed = list(dict.fromkeys(changed))        # (a file rewritten twice, named once)
    console.print(f"{len(names)} result(s) in {time.perf_counter() - t_all:.0f} s; tables "
                  f"rewritten in: {', '.join(str(p) for p in changed) or 'none changed'}",
                  highlight=False)
    _say_stale(console)
    return 0


def _say_stale(console):
    """The stale results the run left (the full set's, marked so in the docs), each with the
    command that refreshes it and the time it took last."""
    stale = []
    for name, result in RESULTS.items():
        record = read_record(name)
        why = staleness(result, record) if record is not None else None
        if why:
            stale.append(f"  {name}: {'; '.join(why)}; refresh with `evohw results {name}` "
                         f"(it took {duration(record['wall_s'])})")
    if stale:
        console.print(f"{len(stale)} result(s) stale, marked so in the docs:\n"
                      + "\n".join(stale), highlight=False, markup=False)


def _check(args):
    """`evohw results --check`: every block's state; 1 when a statement is false."""
    states = block_states()
    if args.json:
        for state in states:
            print(json.dumps(state))
    else:
        for s in states:
            what = "stale" if s["stale"] else "current" if s["stale"] is not None else "?"
            what += ", marked" if s["marked"] else ""
            print(f"{s['doc']}: {s['block']}: {what}" + (f": {s['why']}" if s["why"] else ""))
        wrong = sum(1 for s in states if s["why"])
        print(f"{len(states)} blocks, {sum(1 for s in states if s['stale'])} stale, {wrong} "
              f"with a false statement")
    return 1 if any(s["why"] for s in states) else 0
