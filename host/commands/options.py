"""Argument types and checks shared by the ``evohw`` commands."""

__all__ = ["positive"]


def positive(text):
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise ValueError(f"expected a positive integer, got {value}")
    return value


positive.__name__ = "positive integer"        # argparse names the type in its error
