"""What the compiled kernels share: numba's cache directory and the argument types of their
explicit signatures.

The kernels are compiled when their module is imported (or loaded from the cache), for arrays of
any layout, so a first call in the middle of a simulation (the first swing) costs nothing extra.
What a kernel only reads may be a read-only array (Drake returns some), what it writes may not.
The heaviest kernels are compiled twice (:func:`both_layouts`): for C-contiguous arrays, the
controllers' own, whose inner loops LLVM vectorises (it cannot when a row's stride is unknown),
and for any layout. The compiled code is cached in ``dcm_drake.resources.cache_dir() / "numba"``
(or numba's own ``NUMBA_CACHE_DIR`` if set), not in the installed package.
"""

import numba
from numba.types import Array, boolean, float64, int64

from dcm_drake.resources import cache_dir

if not numba.config.CACHE_DIR:  # (read by each cached function as it is declared)
    numba.config.CACHE_DIR = str(cache_dir() / "numba")

VEC, MAT, TEN = float64[:], float64[:, :], float64[:, :, :]
VEC_IN, MAT_IN, TEN_IN = (Array(float64, n, "A", readonly=True) for n in (1, 2, 3))
IDX, BOOL_IN, MASK = (Array(t, n, "A", readonly=True) for t, n in ((int64, 1), (boolean, 1), (boolean, 2)))


def both_layouts(signature) -> list:
    """``[signature with every array C-contiguous, signature]``: numba's dispatcher takes the first
    for C-contiguous arguments (an exact match) and the second for any others."""

    def contiguous(t):
        return t.copy(layout="C") if isinstance(t, Array) else t

    return [contiguous(signature.return_type)(*map(contiguous, signature.args)), signature]
