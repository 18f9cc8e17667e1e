"""argparse types shared by the commands: a bad argument is refused by argparse (exit 2) with its allowed range."""
from __future__ import annotations

import argparse
from typing import Callable


def integer(minimum: int) -> Callable[[str], int]:
    """An argparse ``type`` for an integer >= ``minimum``."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"{v} is out of range: need >= {minimum}")
        return v

    parse.__name__ = f"integer >= {minimum}"  # argparse names the type in its message
    return parse
