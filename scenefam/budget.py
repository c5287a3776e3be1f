"""The one memory budget: the bytes a job will hold, computed from its inputs before it allocates
them, checked against one documented limit, and refused in one line naming the input.

The limit is ``DEFAULT_BUDGET_BYTES`` (4 GiB: a sixth of a 24 GiB workstation, so two jobs a
core and the machine's other work all fit; every built-in experiment holds well under it), or
the environment variable ``SCENEFAM_MEMORY_BUDGET`` (bytes, or a number with KiB, MiB, GiB or
TiB) where a bigger machine allows more.
"""

from __future__ import annotations

import os
import re

from scenefam.errors import ScenefamError

DEFAULT_BUDGET_BYTES = 4 * 2**30
ENVIRONMENT = "SCENEFAM_MEMORY_BUDGET"
_UNITS = {"": 1, "b": 1, "kib": 2**10, "mib": 2**20, "gib": 2**30, "tib": 2**40}


class BudgetError(ScenefamError, ValueError):
    """A job whose inputs would make it allocate more than the memory budget."""


def memory_budget() -> int:
    """The budget in bytes: ``$SCENEFAM_MEMORY_BUDGET`` where set, else ``DEFAULT_BUDGET_BYTES``.

    Returns
    -------
    int
        The most bytes one job may plan to hold.

    Examples
    --------
    >>> import os
    >>> from scenefam.budget import memory_budget
    >>> os.environ["SCENEFAM_MEMORY_BUDGET"] = "2 GiB"
    >>> memory_budget()
    2147483648
    >>> del os.environ["SCENEFAM_MEMORY_BUDGET"]
    >>> memory_budget() == 4 * 2**30
    True
    """
    text = os.environ.get(ENVIRONMENT, "").strip()
    if not text:
        return DEFAULT_BUDGET_BYTES
    match = re.fullmatch(r"(\d+(?:\.\d+)?)\s*([A-Za-z]*)", text)
    if not match or match.group(2).lower() not in _UNITS or float(match.group(1)) <= 0:
        raise BudgetError(
            f"{ENVIRONMENT}={text!r} is not a size; give bytes, or a number with KiB, MiB, GiB or TiB (e.g. 16GiB)"
        )
    return int(float(match.group(1)) * _UNITS[match.group(2).lower()])


def format_bytes(n: float) -> str:
    """``n`` bytes as the largest binary unit that keeps it at 1 or more (``'1.5 GiB'``).

    Examples
    --------
    >>> from scenefam.budget import format_bytes
    >>> format_bytes(3 * 2**29)
    '1.5 GiB'
    >>> format_bytes(512)
    '512 B'
    """
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size:
            return f"{n / size:.1f} {unit}"
    return f"{int(n)} B"


def check_bytes(nbytes: float, *, what: str, hint: str = "") -> None:
    """Refuse, before any work, a job that would hold ``nbytes`` above the budget.

    Parameters
    ----------
    nbytes : float
        The bytes the job would allocate, computed from its inputs.
    what : str
        The input and the values that ask for it, as the user gave them, e.g.
        ``"interval_deg=0.001 with 40 x 40 views"``.
    hint : str, default ''
        What the user can change.

    Raises
    ------
    BudgetError
        Naming ``what``, the bytes, and the budget with how to raise it.

    Examples
    --------
    >>> from scenefam.budget import check_bytes
    >>> check_bytes(2**20, what="a small table")  # within the budget: nothing happens
    >>> try:
    ...     check_bytes(2**50, what="a huge table", hint="ask for less")
    ... except ValueError as exc:
    ...     print(exc)
    a huge table needs 1024.0 TiB, above the memory budget of 4.0 GiB ($SCENEFAM_MEMORY_BUDGET); ask for less
    """
    budget = memory_budget()
    if nbytes > budget:
        raise BudgetError(
            f"{what} needs {format_bytes(nbytes)}, above the memory budget of {format_bytes(budget)} "
            f"(${ENVIRONMENT}){'; ' + hint if hint else ''}"
        )
