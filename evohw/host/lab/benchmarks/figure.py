"""A measured figure of a benchmark."""

__all__ = ["Figure"]


class Figure:
    """One measured figure: what, how much, in which unit, and how it was measured."""

    def __init__(self, name, value, unit, note=""):
        self.name, self.value, self.unit, self.note = name, value, unit, note
