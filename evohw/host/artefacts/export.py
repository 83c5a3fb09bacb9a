"""`evohw vfpga export`: an evolved chromosome as a standalone, formally checked Verilog module.

:func:`export_chromosome` writes the optimised module and its gate netlist
(:func:`evohw.sim.toolchain.formal.export_controller`), proves both equal to the generic vFPGA with
that configuration on all 2^32 words and to the model's equivalent table on the 570 reachable
words (:func:`~evohw.sim.toolchain.formal.prove_equivalent`,
:func:`~evohw.sim.toolchain.formal.prove_table`), and writes a JSON report beside them: sizes (Yosys
cells, gates, ECP5 LUT4 of the specialised module beside the generic vFPGA's) and the proofs'
verdicts.
"""

import json
from pathlib import Path

from evohw.sim.toolchain.formal import (
    chromosome_digest,
    export_controller,
    prove_equivalent,
    prove_table,
)
from evohw.sim.vfpga.codec import read_chromosome

__all__ = ["GENERIC_ECP5", "ExportFailed", "export_chromosome", "default_name"]

#: The generic vFPGAs' ECP5 sizes (``evohw synth vfpga_fixed vfpga_reducing``: all cells, LUT4),
#: printed beside a specialised module's for comparison.
GENERIC_ECP5 = {"fixed": dict(cells=6565, LUT4=4232), "reducing": dict(cells=4371, LUT4=3144)}


class ExportFailed(ValueError):
    """A written module failed one of its proofs (the message names the file and the
    counterexample word)."""


def default_name(output):
    """The module name when none is given: the output file's stem (``controller.v`` ->
    ``controller``)."""
    return Path(output).stem


def export_chromosome(chromosome, output, *, name=None, gates=None, prove=True, ecp5=True,
                      report=None):
    """Export the chromosome file ``chromosome`` as Verilog module ``name`` (default: the stem
    of ``output``) to ``output``, its gate netlist to ``gates`` (default
    ``<stem>_gates.v``) and a JSON report to ``report`` (default ``<stem>.json``).

    With ``prove`` both files are proven equal to the generic vFPGA (all 2^32 words) and the
    optimised module to the equivalent table (570 reachable words); a failed proof raises
    :class:`ExportFailed` after the report is written. Returns the report dict.
    """
    arch, bits = read_chromosome(chromosome)
    output = Path(output)
    name = default_name(output) if name is None else name
    result = export_controller(arch, bits, name, output, gates, ecp5=ecp5)
    data = dict(chromosome=str(chromosome), sha256=chromosome_digest(arch, bits),
                **result.to_dict(), generic_ecp5=GENERIC_ECP5[arch.name], proofs=[])
    failed = []
    if prove:
        proofs = [prove_equivalent(arch, bits, result.verilog, name,
                                   work_dir=result.work_dir / "equivalence"),
                  prove_equivalent(arch, bits, result.gates, name,
                                   work_dir=result.work_dir / "equivalence-gates"),
                  prove_table(arch, bits, result.verilog, name,
                              work_dir=result.work_dir / "table")]
        for proof, path in zip(proofs, (result.verilog, result.gates, result.verilog)):
            data["proofs"].append(dict(proof.to_dict(), file=str(path)))
            if not proof.proven:
                word = ("" if proof.counterexample is None
                        else f", counterexample sensor word {proof.counterexample:#010x}")
                failed.append(f"{path}: proof failed: {proof.what}{word}; log {proof.log}")
    report = Path(report) if report else output.with_suffix(".json")
    report.write_text(json.dumps(data, indent=2) + "\n")
    data["report"] = str(report)
    if failed:
        raise ExportFailed("; ".join(failed))
    return data
