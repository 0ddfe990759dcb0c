"""The console the CLI prints its tables on: the terminal's width, or, where stdout is not a terminal (a pipe,
a file, a test), wide enough that no table is cut or wrapped at rich's default of 80 columns."""

import os

from rich.console import Console

PIPED_WIDTH = 1000  # columns: tables take their natural width below this


def tables(soft_wrap: bool = False) -> Console:
    """A Console on stdout as it is now (`COLUMNS` set by the user still wins); soft_wrap: long text lines
    are left to the terminal, not broken (a table's title then stays left, not centred)."""
    console = Console(soft_wrap=soft_wrap)
    if not console.is_terminal and not os.environ.get("COLUMNS"):
        console.width = PIPED_WIDTH
    return console
