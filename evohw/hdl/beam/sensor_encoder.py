"""Sensor encoder: the beam state as the controller's 32-bit one-hot input word."""

from amaranth.hdl import Cat, Module
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.layouts import BeamState, SensorWord
from evohw.params.beam import BeamParams

__all__ = ["SensorEncoder", "one_hot_bins", "sensor_word_constant"]


def one_hot_bins(value, edges):
    """The one-hot bin of ``value`` among ``edges`` (ascending): bit k is set when ``value`` is
    >= edge k-1 and < edge k. Combinational comparators."""
    # thermometer[k] = value >= edges[k-1], with thermometer[0] = 1 and a 0 appended on top
    therm = Cat(1, *(value >= e for e in edges), 0)
    return Cat(therm[k] & ~therm[k + 1] for k in range(len(edges) + 1))


def sensor_word_constant(x, v, b, params):
    """The sensor word of integers ``x``, ``v``, ``b`` as a :data:`SensorWord` initialiser (a
    register's ``init``)."""
    def bin_of(value, edges):
        return 1 << sum(value >= e for e in edges)
    return {"ball": bin_of(x, params.ball_edges), "speed": bin_of(v, params.speed_edges),
            "beam": bin_of(b, params.beam_edges)}


class SensorEncoder(wiring.Component):
    """Comparators against the bin edges, giving a thermometer code per field that is turned into
    one-hot: bin k is set when the value is >= edge k-1 and < edge k. Bit-exact with
    :func:`evohw.sim.beam.model.sensor_word`. Combinational.

    Parameters
    ----------
    params : BeamParams

    Members
    -------
    state : In(BeamState)
    word : Out(SensorWord)
        One-hot ball, speed and beam fields.
    """

    def __init__(self, params=None):
        params = BeamParams.ensure(params)
        self._params = params
        super().__init__({
            "state": In(BeamState),
            "word":  Out(SensorWord),
        })

    @property
    def params(self):
        return self._params

    #: Combinational.
    latency = 0

    def elaborate(self, platform):
        m = Module()
        p = self._params
        m.d.comb += [
            self.word.ball.eq(one_hot_bins(self.state.x, p.ball_edges)),
            self.word.speed.eq(one_hot_bins(self.state.v, p.speed_edges)),
            self.word.beam.eq(one_hot_bins(self.state.b, p.beam_edges)),
        ]
        return m
