"""The published figures cannot go stale silently: every marked table of README.md and docs/*.md
is its record's rendering, and its record was measured with the parameters the code has now
(host/lab/results/; `make results` regenerates them). Fast: nothing is measured here."""

import dataclasses
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from evohw.host.cli import main
from evohw.host.lab import results
from evohw.host.records.files import write_json_atomic
from evohw.host.lab.results import catalogue
from evohw.params import beam

ROOT = Path(__file__).resolve().parents[1]



def _patch(monkeypatch, name, value):
    """Set ``name`` in every module of the results package that has it (each module reads its
    own globals)."""
    from evohw.host.lab.results import catalogue, freshness, markdown
    for module in (catalogue, freshness, markdown):
        if hasattr(module, name):
            monkeypatch.setattr(module, name, value)

def _marked():
    """``{result name: [files]}`` of every marked block in the checkout."""
    found = {}
    for path in results.markdown_files(ROOT):
        for name, _ in results.blocks(path.read_text()):
            found.setdefault(name, []).append(str(path.relative_to(ROOT)))
    return found


def test_every_published_table_is_fresh_and_not_edited_by_hand():
    assert _marked(), "no marked result tables found in README.md or docs/"
    problems = results.check_blocks(ROOT)
    assert not problems, ("stale or edited result tables; regenerate them (`make results`, "
                          "`make results FULL=1` or `evohw results NAME`):\n"
                          + "\n".join(map(str, problems)))


def test_a_changed_beam_constant_fails_the_check_and_names_the_tables(monkeypatch):
    # (a block stale already, or with no record, is not this test's)
    marked = {s["block"] for s in results.block_states(ROOT) if s["stale"] or s["why"]}
    default = beam.CALIBRATIONS[beam.DEFAULT_CALIBRATION]
    monkeypatch.setitem(beam.CALIBRATIONS, beam.DEFAULT_CALIBRATION,
                        dataclasses.replace(default, stop_left=default.stop_left - 1))
    problems = results.check_blocks(ROOT)
    stale = {p.name for p in problems if "stale" in p.why and p.name not in marked}
    on_beam = {name for name in _marked() if "beam" in results.RESULTS[name].depends
               and results.read_record(name, ROOT) is not None} - marked
    assert on_beam, "no marked table depends on the beam"
    assert stale == on_beam
    for p in problems:
        if p.name in marked:
            continue
        assert "its parameters changed (beam)" in p.why and f"evohw results {p.name}" in p.why


def test_a_table_edited_by_hand_fails_the_check(tmp_path):
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    name, path = next((n, Path(files[0])) for n, files in _marked().items())
    text = (tmp_path / path).read_text()
    start = text.index(f"<!-- results: {name} -->")
    cut = text.index("|---|", start)            # the first figure after the header row
    (tmp_path / path).write_text(text[:cut] + "|---|\n| typed | in |" + text[cut + 5:])
    problems = results.check_blocks(tmp_path)
    assert [(p.path, p.name) for p in problems if "edited by hand" in p.why] == [(str(path), name)]


def _fake_record(root, name="freeroll"):
    record = dict(name=name, command="evohw freeroll", about="", date="2026-12-18 10:00 UTC",
                  commit="0" * 40, dirty=False, machine=dict(cores=2, cpu="CPU", system="Linux"),
                  wall_s=1.5, calibration="evolution",
                  params=results.params_hashes(results.RESULTS[name].depends), versions={},
                  code=results.RESULTS[name].code_digests(),
                  tables=[dict(columns=["a", "b|c"], rows=[["1", "2"]])], figures=None)
    record["seal"] = results.seal(record)
    write_json_atomic(results.results_dir(root) / f"{name}.json", record)
    return record


def test_blocks_are_rewritten_from_records_and_then_pass(tmp_path):
    (tmp_path / "docs").mkdir()
    record = _fake_record(tmp_path)
    page = tmp_path / "docs" / "page.md"
    page.write_text("before\n<!-- results: freeroll -->\nold text\n<!-- /results -->\nafter\n")
    (tmp_path / "README.md").write_text("<!-- results: nonesuch -->\n<!-- /results -->\n")
    assert results.rewrite_blocks(tmp_path) == [page]
    text = page.read_text()
    assert text.startswith("before\n<!-- results: freeroll -->\n| a | b\\|c |\n|---|---|\n| 1 | 2 |")
    assert "`evohw freeroll`" in text and "2026-12-18" in text and "2 cores, CPU" in text
    assert text.endswith("</sub>\n<!-- /results -->\nafter\n")
    assert results.render(record) in text
    problems = results.check_blocks(tmp_path)
    assert [(p.path, p.name) for p in problems] == [("README.md", "nonesuch")]
    assert "no result of that name" in problems[0].why
    assert results.rewrite_blocks(tmp_path) == []       # a second rewrite changes nothing


def test_a_stale_block_is_marked_in_words_and_a_false_mark_is_named(tmp_path, monkeypatch,
                                                                     capsys):
    (tmp_path / "docs").mkdir()
    _fake_record(tmp_path)
    page = tmp_path / "docs" / "page.md"
    page.write_text("<!-- results: freeroll -->\n<!-- /results -->\n")
    (tmp_path / "README.md").write_text("")
    results.rewrite_blocks(tmp_path)
    [state] = results.block_states(tmp_path)
    assert state == dict(block="freeroll", doc="docs/page.md", stale=False, marked=False,
                         why=None)
    # the beam changes: the block is stale, and its text does not say so yet
    monkeypatch.setattr(beam, "PULSE_STEP", {**beam.PULSE_STEP, 8: 1251})
    [state] = results.block_states(tmp_path)
    assert state["stale"] and not state["marked"]
    assert state["why"].startswith("stale but not marked: since then its parameters changed "
                                   "(beam)")
    # re-rendered, it says so in words: where it was measured and what changed since
    results.rewrite_blocks(tmp_path)
    text = page.read_text()
    assert f"{results.STALE_MARK} These figures were measured at 0000000 on 2026-12-18; since " \
           "then its parameters changed (beam). They stand until re-measured with `evohw " \
           "results freeroll` (it took 1.5 s).</sub>" in text
    [state] = results.block_states(tmp_path)
    assert state["stale"] and state["marked"] and state["why"] is None
    # in the README a stale block is a problem, marked or not
    (tmp_path / "README.md").write_text(text)
    readme = [s for s in results.block_states(tmp_path) if s["doc"] == "README.md"]
    assert readme[0]["why"].startswith("stale in the README: since then its parameters changed "
                                       "(beam)")
    (tmp_path / "README.md").write_text("")
    # the beam as it was: the mark is now false
    monkeypatch.undo()
    [state] = results.block_states(tmp_path)
    assert not state["stale"] and state["marked"]
    assert state["why"].startswith("marked stale but current")
    # --check prints every block's state, as JSON a block with --json, and exits 1
    _patch(monkeypatch, "SOURCE_CHECKOUT", tmp_path)
    assert main(["results", "--check", "--json"]) == 1
    [line] = capsys.readouterr().out.splitlines()
    assert json.loads(line) == dict(block="freeroll", doc="docs/page.md", stale=False,
                                    marked=True, why=state["why"])
    results.rewrite_blocks(tmp_path)
    assert main(["results", "--check"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "docs/page.md: freeroll: current", "1 blocks, 0 stale, 0 with a false statement"]
    assert main(["results", "--json"]) == 1
    assert "--json goes with --check" in capsys.readouterr().err


def test_a_missing_record_is_named(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "README.md").write_text("<!-- results: freeroll -->\n<!-- /results -->\n")
    [problem] = results.check_blocks(tmp_path)
    assert "no record docs/results/freeroll.json" in problem.why


def test_a_current_record_is_kept_and_stale_after_a_change(tmp_path, monkeypatch):
    record = _fake_record(tmp_path)
    result = results.RESULTS["freeroll"]
    assert results.is_fresh(result, record)            # (made at another commit: no matter)
    assert not results.is_fresh(result, None)
    assert not results.is_fresh(result, dict(record, code=None))
    monkeypatch.setattr(beam, "PULSE_STEP", {**beam.PULSE_STEP, 8: 1251})
    assert not results.is_fresh(result, record)


def test_the_parameter_hash_is_the_same_in_every_process():
    code = ("from evohw.host.lab.results import GROUPS, group_hash\n"
            "print(' '.join(group_hash(g) for g in GROUPS))")
    runs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True).stdout for _ in range(2)}
    assert runs == {" ".join(results.group_hash(g) for g in results.GROUPS) + "\n"}


def test_a_systems_vfpga_variant_is_in_its_hash(monkeypatch):
    from evohw.params import systems
    before = results.group_hash("systems")
    monkeypatch.setitem(systems.SYSTEMS, "ch9", systems.SYSTEMS["ch9"].with_(vfpga="two-stage"))
    assert results.group_hash("systems") != before
    assert systems.SYSTEMS["fixed-ch9"].to_dict()["vfpga"] == "combinational"


def test_every_result_declares_known_groups_and_a_command():
    for name, r in results.RESULTS.items():
        assert r.name == name and r.command and set(r.depends) <= set(results.GROUPS)
        assert callable(r.produce), name
        assert r.entries and all(e.startswith("evohw.") for e in r.entries), name
    assert set(results.QUICK) < set(results.RESULTS)
    with pytest.raises(ValueError, match="unknown parameter group 'nope'"):
        results.group_hash("nope")


def test_unknown_result_names_are_refused_by_name(capsys):
    assert main(["results", "engine", "nonesuch"]) == 1
    err = capsys.readouterr().err
    assert "unknown result(s): engine, nonesuch" in err


def test_a_parameter_without_a_fixed_form_is_refused(monkeypatch):
    # (its repr could hold an address, so its hash would change from one process to the next)
    monkeypatch.setattr(beam, "EQ", object())
    with pytest.raises(TypeError, match="no canonical form for a object parameter"):
        results.group_hash("beam")


def test_the_make_targets_take_pytests_tally_from_its_last_line():
    tally = catalogue._PYTEST_TALLY.findall
    assert tally("==== 926 passed, 1 skipped in 682.17s (0:11:22) ====") == \
        ["926 passed, 1 skipped"]
    assert tally("= 2 failed, 501 passed, 3 warnings in 64.70s (0:01:04) =") == \
        ["2 failed, 501 passed, 3 warnings"]
    assert tally("make: Nothing to be done for 'setup'.") == []
    assert [t for t, _ in results.MAKE_TARGETS][:4] == ["make setup", "make sim", "make check",
                                                       "make test"]
    assert catalogue._EVOLVE_OUTCOME.findall(
        "reached 300,000 ms: best 300,000 ms after 20,370 generations, 15.5 s") == \
        ["reached 300,000 ms: best 300,000 ms after 20,370 generations"]


def test_the_command_names_the_pages_a_measured_result_rewrote(tmp_path, monkeypatch, capsys):
    # (the page is rewritten as soon as its result is recorded; the summary must still name it)
    (tmp_path / "docs").mkdir()
    page = tmp_path / "docs" / "page.md"
    page.write_text("<!-- results: fake -->\n<!-- /results -->\n")
    (tmp_path / "README.md").write_text("no results here\n")
    _patch(monkeypatch, "SOURCE_CHECKOUT", tmp_path)
    monkeypatch.setitem(results.RESULTS, "fake", results.Result(
        "fake", "evohw fake", ("beam",), lambda context: dict(
            tables=[dict(columns=["a"], rows=[["1"]])], figures=None),
        code=("evohw.params.beam",)))
    _patch(monkeypatch, "provenance", lambda: ({}, dict(commit="0" * 40, dirty=False)))
    _patch(monkeypatch, "_code_dirty", lambda dirty: dirty)
    assert main(["results", "fake", "--work", str(tmp_path / "work")]) == 0
    assert "| a |\n|---|\n| 1 |" in page.read_text()
    assert f"tables rewritten in: {page}" in capsys.readouterr().out.replace("\n", "")


def test_a_record_keeps_the_code_it_measured_and_goes_stale_when_that_code_changes(
        tmp_path, monkeypatch):
    from evohw.host.lab.results import code
    root = tmp_path / "checkout"
    shutil.copytree(ROOT / "params", root / "params")
    shutil.copytree(ROOT / "sim" / "beam", root / "sim" / "beam")
    (root / "evohw").mkdir()
    for package in ("evohw", "sim"):
        shutil.copy(ROOT / package / "__init__.py", root / package / "__init__.py")
    subprocess.run(["git", "init", "-q", str(root)], check=True)
    subprocess.run(["git", "-C", str(root), "add", "."], check=True)
    reader = code.TreeReader(root)
    result = results.RESULTS["freeroll"]           # the beam model's free roll
    digests = result.code_digests(reader)
    assert "sim/beam/model.py" in digests and "params/beam.py" in digests
    assert not any(p.startswith(("host/", "hdl/")) for p in digests)
    record = dict(name="freeroll", dirty=False, params=results.params_hashes(result.depends),
                  code=digests)
    assert results.staleness(result, record, reader) == []
    # a comment, a docstring or a reflowed line is not a change of the code
    model = root / "sim" / "beam" / "model.py"
    text = model.read_text()
    model.write_text(text.replace('"""', '"""Reworded. ', 1) + "\n# a comment\n")
    assert results.staleness(result, record, code.TreeReader(root)) == []
    # a changed line of code is, and the stale mark names the file
    model.write_text(text + "\nEXTRA = 1\n")
    assert results.staleness(result, record, code.TreeReader(root)) == [
        "since then the code it measures changed (sim/beam/model.py)"]
    # a record measured on uncommitted changes keeps no code: it says so
    assert results.staleness(result, dict(record, code=None, dirty=True), reader) == [
        "it was measured on uncommitted changes, so no commit holds the code it measured"]
    # the same digests read from a commit through git
    subprocess.run(["git", "-C", str(root), "add", "."], check=True)
    subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t",
                    "commit", "-qm", "x"], check=True)
    with code.GitReader("HEAD", root) as git:
        assert result.code_digests(git) == result.code_digests(code.TreeReader(root))
    with pytest.raises(OSError, match="is not in this repository"):
        code.GitReader("0" * 40, root)


def test_a_record_edited_by_hand_is_named_with_its_fields(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "README.md").write_text("")
    record = _fake_record(tmp_path)
    page = tmp_path / "docs" / "page.md"
    page.write_text("<!-- results: freeroll -->\n<!-- /results -->\n")
    results.rewrite_blocks(tmp_path)
    assert results.check_blocks(tmp_path) == []
    assert results.unsealed_fields(record) == []
    edited = dict(record, tables=[dict(columns=["a", "b|c"], rows=[["1", "3"]])])
    edited["code"] = dict(edited["code"], **{"sim/beam/model.py": "0" * 16})
    write_json_atomic(results.results_dir(tmp_path) / "freeroll.json", edited)
    [problem] = results.check_blocks(tmp_path)
    assert problem.name == "freeroll" and problem.why.startswith(
        "docs/results/freeroll.json is not as the tool wrote it: its code, tables differ from "
        "its seal")


def test_a_measurement_is_refused_on_a_dirty_tree(monkeypatch, capsys):
    _patch(monkeypatch, "provenance", lambda: ({}, dict(commit="0" * 40, dirty=True)))
    _patch(monkeypatch, "_code_dirty", lambda dirty: dirty)
    assert main(["results", "freeroll"]) == 1
    assert "evohw results measures from a clean tree only" in capsys.readouterr().err
    _patch(monkeypatch, "provenance", lambda: ({}, None))
    assert main(["results", "freeroll"]) == 1
    assert "measures from a git checkout only" in capsys.readouterr().err


def test_a_record_with_int_keys_reads_back_as_sealed(tmp_path):
    """JSON turns int keys into strings, which sort otherwise (1, 2, 10 against "1", "10",
    "2"): a record is sealed as it is read back, so a producer's per-seed dict passes."""
    started = dict(date="2026-12-18 10:00 UTC", git=dict(commit="0" * 40, dirty=False),
                   machine=dict(cores=2, cpu="CPU", system="Linux"), versions={}, code={})
    produced = dict(tables=[dict(columns=["seed"], rows=[["1"]])],
                    figures=dict(generations={1: 5, 2: 7, 10: 9}))
    path = results.write_record(results.RESULTS["freeroll"], produced, 1.0, root=tmp_path,
                                started=started)
    assert results.unsealed_fields(json.loads(path.read_text())) == []


def test_the_table_9_4_record_names_each_event_as_the_thesis_does():
    """The trace calibration shows every Table 9-4 event at the thesis' ms; the evolution one
    turns the beam bin a ms late and sees the ball leave the slow bin far later (its symmetric
    speed edges), each event found by the bins that change in it."""
    produced = catalogue._table_9_4(None)
    [table] = produced["tables"]
    rows = {(r[0], r[1]): r[2:] for r in table["rows"]}
    assert table["columns"][-2:] == ["evohw ms, `evolution`", "evohw ms, `trace`"]
    assert all(trace == thesis for (thesis, evolution, trace) in rows.values())
    assert rows["0", "beam 9→8"] == ["16", "17 (+1)", "16"]
    assert rows["0", "speed 1→0"] == ["157", "240 (+83)", "157"]
    assert rows["1", "right end-stop"] == ["1,096", "1,086 (-10)", "1,096"]
    assert produced["figures"]["worst_difference_ms"] == {"evolution": 83, "trace": 0}


def test_a_studys_markdown_table_becomes_a_records_table():
    text = "| a | b |\n|---|---|\n| 1 | x y |\n| 2 | – |\n"
    assert catalogue._markdown_table(text) == dict(columns=["a", "b"],
                                                 rows=[["1", "x y"], ["2", "–"]])


def test_the_make_sim_record_runs_the_seed_make_sim_does():
    import re
    makefile = (ROOT / "Makefile").read_text()
    seed = re.search(r"^SEED\s*\?=\s*(\d+)\s*$", makefile, re.MULTILINE)
    assert seed and int(seed.group(1)) == catalogue.MAKE_SIM_SEED == 1
    assert catalogue.MAKE_SIM_SEED in catalogue.MAKE_SIM_PEERS
