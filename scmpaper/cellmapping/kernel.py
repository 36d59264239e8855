"""Which implementation the cell map and the non-dominance filter use.

``"compiled"`` (the default): the numba kernels of :mod:`.compiled`, one cell at a time,
for the centre step rule with the fast Fliege-Svaiter solver (up to three objectives) and
for the filter of two or three objectives. ``"numpy"``: the vectorised reference code of
:mod:`.cellmap`, :mod:`.descent` and :mod:`.pareto`. Both give the same maps and the same
masks; cases the kernels do not cover always use the numpy code.

The choice is a module attribute, read at each call, because
:func:`scmpaper.cellmapping.scm.solve` reaches these functions through several layers::

    import scmpaper.cellmapping.kernel
    scmpaper.cellmapping.kernel.DEFAULT = "numpy"   # the reference everywhere

The functions that use it also take ``kernel=`` for one call.
"""

from __future__ import annotations

from .._checks import one_of

#: The implementations.
KERNELS = ("numpy", "compiled")
#: The implementation used when a call does not name one.
DEFAULT = "compiled"


def check_kernel(kernel: str | None) -> str:
    """The kernel name, checked; None means :data:`DEFAULT`.

    Parameters
    ----------
    kernel : {"numpy", "compiled"} or None
        Implementation.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If `kernel` (or :data:`DEFAULT`) is not one of :data:`KERNELS`.
    """
    return one_of(DEFAULT if kernel is None else kernel, KERNELS, "kernel")
