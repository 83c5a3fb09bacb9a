"""Recorded runs of the software GA on the lookup-table tasks (thesis ch. 7).

A run set directory (default ``runs/lut-<plant>-<UTC time>-s<seed>``) is itself a
:class:`evohw.host.records.record.RunRecord`:

* ``config.json``, ``runs.jsonl`` (one line per finished run), ``summary.json`` (the set's
  summary), ``fitness.png`` (best and mean fitness vs generation, every run);
* ``s<seed>/`` per run, also a run record: ``config.json``, the log (one entry per
  generation), ``summary.json`` (with the best table), ``best_table.npy`` (uint8 levels),
  ``table.png`` (the table as a heat map with the robot's path) and ``motion.png``.
"""

import datetime as _dt
import json
import statistics
from pathlib import Path

import numpy as np

from evohw.host.lab.swga.ga import BEAM_GA, PENDULUM_GA, evolve
from evohw.host.plots import lut as lut_plots
from evohw.host.records.record import DEFAULT_RUNS_DIR, RunRecord, read_checkpoint, write_checkpoint
from evohw.params.beam import BeamParams
from evohw.sim.lut.beam import BeamTask
from evohw.sim.lut.pendulum import PendulumTask

__all__ = ["make_task", "run_one", "run_set", "default_set_dir"]


def make_task(plant, speeds=2, pulse_ms=4, start="lut", spread=12.0, angles=18,
              calibration=None):
    """The task and GA settings of an experiment. Returns ``(task, GAConfig)``. ``calibration``
    names the beam constants (default: the default calibration)."""
    if plant == "beam":
        starts = tuple(spread * k / 3 for k in range(-3, 4))
        params = BeamParams() if calibration is None else BeamParams().calibrated(calibration)
        return BeamTask(speeds, pulse_ms, params, starts_deg=starts, start=start), BEAM_GA
    if plant == "pendulum":
        return PendulumTask(angles), PENDULUM_GA
    raise ValueError(f"plant must be 'pendulum' or 'beam', got {plant!r}")


def _plots(task, result, run_dir):
    best = result["best"]
    traces = task.traces(best)
    labels = task.start_labels
    if isinstance(task, BeamTask):
        moves = task.moves[best]
        show = max(range(len(traces)), key=lambda k: (len(traces[k]["cell"]), k))
        lut_plots.plot_beam_table(run_dir / "table.png", moves, task.step, traces[show],
                                  task.params, title=f"Evolved beam table ({task.speeds} speeds, "
                                  f"{task.pulse_ms} ms), path from {labels[show]}")
        lut_plots.plot_beam_motion(run_dir / "motion.png", list(zip(labels, traces)),
                                   task.params, seconds=min(10.0, task.run_ms / 1000))
    else:
        # Per side, the start held longest (the larger angle on a tie).
        sides = (np.nonzero(task.starts_deg < 0)[0], np.nonzero(task.starts_deg > 0)[0])
        ends = [max(side, key=lambda k: (len(traces[k]["t"]), abs(task.starts_deg[k])))
                for side in sides]
        lut_plots.plot_pendulum_table(run_dir / "table.png", best,
                                      [(labels[k], traces[k]) for k in ends],
                                      title=f"Evolved pendulum table (starts +-{task.angles})")
        lut_plots.plot_pendulum_motion(run_dir / "motion.png", list(zip(labels, traces)))


def run_one(task, ga, seed, run_dir=None, *, plots=True, on_generation=None, should_stop=None):
    """One GA run, recorded in ``run_dir`` (a :class:`RunRecord`) when given. Returns the
    run's summary dict (``seed, generations, best_fitness_s, success, wall_s, ...``).

    When ``should_stop()`` turns true the run ends after its generation: the best table so
    far, the plots and a summary marked ``interrupted`` are written with a checksummed
    checkpoint (population, scores, generation, random state). Called again with the same
    ``run_dir``, a finished run is returned as it is and an interrupted one goes on exactly."""
    record, resume_from = None, None
    if run_dir is not None:
        if (Path(run_dir) / "config.json").exists():
            record = RunRecord.open(run_dir)
            done = record.summary() if record.path("summary.json").exists() else None
            if isinstance(done, dict) and not done.get("interrupted"):
                return dict(done, dir=str(record.dir), history=record.read_log())
            if record.checkpoint_path.exists():
                resume_from = read_checkpoint(record)
                record.truncate_log(len(resume_from["history"]))
            else:
                record.truncate_log(0)
        else:
            kind = getattr(task, "record_kind", None) or f"lut-{task.describe()['plant']}"
            record = RunRecord.create(kind,
                                      dict(task=task.describe(), ga=ga.to_dict()), seed=seed,
                                      out=run_dir)

    def logged(entry):
        if record is not None:
            record.log(entry)
        if on_generation is not None:
            on_generation(entry)

    result = evolve(task, ga, seed, on_generation=logged, should_stop=should_stop,
                    resume_from=resume_from)
    summary = dict(seed=seed, generations=result["generations"],
                   best_fitness_s=result["best_s"], success=result["success"],
                   wall_s=round(result["wall_s"], 3), evaluations=result["evaluations"],
                   best_per_start_s=task.start_seconds(result["best_per_start"]).tolist())
    if result["interrupted"]:
        summary["interrupted"] = True
    if record is not None:
        if result["interrupted"]:
            write_checkpoint(record, result["state"])
        np.save(record.path("best_table.npy"), result["best"])
        if plots:
            _plots(task, result, record.dir)
        record.finish(dict(summary, best_table=result["best"].tolist()))
        summary["dir"] = str(record.dir)
    summary["history"] = result["history"]
    return summary


def default_set_dir(plant, seed):
    """``runs/lut-<plant>-<UTC time>-s<seed>``."""
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S")
    return DEFAULT_RUNS_DIR / f"lut-{plant}-{stamp}-s{seed}"


def run_set(plant, options, task, ga, seeds, out, *, plots=True, on_run=None,
            on_generation=None, should_stop=None):
    """Independent runs, one per seed, recorded in the run set directory ``out``; returns the
    set's summary: ``generations`` (median over runs), ``best_fitness_s`` (best run),
    ``success`` (every run solved), ``wall_s`` (total) and ``runs`` (per run).
    ``on_run(k, seed)`` is called before run k starts, ``on_generation(entry)`` with each
    generation's entry. When ``should_stop()`` turns true the run under way stops (see
    :func:`run_one`) and the set's summary says ``interrupted``; the same call with the same
    ``out`` keeps the finished runs and goes on."""
    config = dict(plant=plant, **options, seeds=seeds, task=task.describe(), ga=ga.to_dict())
    out = Path(out)
    if (out / "config.json").exists():          # an interrupted set: the same one, continued
        record = RunRecord.open(out)
        if record.config["config"] != json.loads(json.dumps(config)):
            raise ValueError(f"{out} holds a run set with other options; choose another --out")
        if isinstance(record.summary() if record.path("summary.json").exists() else None,
                      dict) and not record.summary().get("interrupted"):
            raise FileExistsError(f"{out} holds a finished run set; choose another --out")
    else:
        record = RunRecord.create(f"lut-{plant}-set", config, seed=seeds[0], out=out)
    summaries = []
    for k, seed in enumerate(seeds):
        if on_run is not None:
            on_run(k, seed)
        summary = run_one(task, ga, seed, out / f"s{seed}", plots=plots,
                          on_generation=on_generation, should_stop=should_stop)
        summaries.append(summary)
        if summary.get("interrupted"):
            record.finish(dict(plant=plant, interrupted=True, dir=str(record.dir),
                               runs=[{key: v for key, v in s.items() if key != "history"}
                                     for s in summaries]))
            return record.summary()
    record.path("runs.jsonl").write_text("".join(
        json.dumps({key: v for key, v in s.items() if key != "history"}) + "\n"
        for s in summaries))
    if plots:
        what = (f"beam, {options['speeds']} speeds, {options['pulse_ms']} ms, "
                f"{options['start']} start" if plant == "beam"
                else f"pendulum, starts +-{options['angles']} deg")
        lut_plots.plot_fitness(out / "fitness.png", [(f"seed {s['seed']}", s["history"])
                                                     for s in summaries],
                               max_s=task.max_s, goal_s=task.best_possible_s,
                               title=f"Fitness vs generation ({what})")
    runs = [{key: v for key, v in s.items() if key != "history"} for s in summaries]
    final = dict(plant=plant, **options, max_fitness_s=task.max_s,
                 best_possible_s=task.best_possible_s,
                 generations=statistics.median_low(s["generations"] for s in runs),
                 best_fitness_s=max(s["best_fitness_s"] for s in runs),
                 success=all(s["success"] for s in runs),
                 wall_s=round(sum(s["wall_s"] for s in runs), 3), dir=str(record.dir),
                 runs=runs)
    record.finish(final)
    return final
