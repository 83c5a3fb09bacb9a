"""The controls the host sends (start, pause, stop, reset, graphics off), each a flag until the
state that acts on it clears it."""

from amaranth.hdl import Module
from amaranth.lib import data, wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.protocol import CommandData, command_signature
from evohw.params.board import command

__all__ = ["PendingControls", "CONTROLS", "ControlFlags", "StartArgs"]

#: Commands that act on the evolution: a flag each (a repeat before it acts is the same).
CONTROLS = ("start", "pause", "stop", "reset", "graphics_off")
#: A flag per control.
ControlFlags = data.StructLayout({name: 1 for name in CONTROLS})
#: The fields of a "start" with data (seed, target, generation limit, report period, flags).
StartArgs = CommandData["start"].shape


class PendingControls(wiring.Component):
    """A flag per control, set when one arrives and cleared (``clear``) by the state that acts
    on it. A control that arrives on the clock its flag is cleared is kept: the arrival wins,
    so none is lost. A "start" also keeps whether it carried data (a new evolution; without
    data it resumes) and its fields.

    Members
    -------
    commands : In(evohw.hdl.board.protocol.command_signature())
        The received commands (the query queue reads the same stream).
    clear : In(ControlFlags)
        Clear these flags on this clock.
    pending : Out(ControlFlags)
        The controls that arrived and were not yet acted on.
    start_data : Out(1)
        The last "start" carried data.
    start : Out(StartArgs)
        The last "start"'s fields.
    """

    def __init__(self):
        super().__init__({
            "commands":   In(command_signature()),
            "clear":      In(ControlFlags),
            "pending":    Out(ControlFlags),
            "start_data": Out(1),
            "start":      Out(StartArgs),
        })

    def elaborate(self, platform):
        m = Module()
        received = self.commands.payload
        for name in CONTROLS:
            with m.If(self.clear[name]):
                m.d.sync += self.pending[name].eq(0)
        with m.If(self.commands.valid):           # (after the clears: an arrival wins)
            for name in CONTROLS:
                with m.If(received.code == command(name).code):
                    m.d.sync += self.pending[name].eq(1)
            with m.If(received.code == command("start").code):
                m.d.sync += [self.start_data.eq(received.length != 0),
                             self.start.eq(received.data.start)]
        return m
