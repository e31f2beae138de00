"""ArrayTable: a compiled kernel's views of its rows are the arrays themselves."""

import copy
import pickle

import numba
import numpy as np
import pytest

from dcm_drake._array_table import TABLE, ArrayTable, flags, idx, mask, mat, ten, vec


@numba.njit(numba.float64(TABLE))
def _read_and_write(t):
    """Reads one entry of each kind of view and writes one into each float view."""
    a, b, c, i, f, m = vec(t, 0), mat(t, 1), ten(t, 2), idx(t, 3), flags(t, 4), mask(t, 5)
    a[-1] = -1.0
    b[1, 2] = -2.0
    c[1, 2, 3] = -3.0
    return a[1] + b[2, 0] + c[0, 1, 2] + i[2] + (1000.0 if f[1] else 0.0) + (5000.0 if m[1, 0] else 0.0)


def test_views_read_and_write_the_arrays():
    arrays = [np.arange(5.0), np.arange(12.0).reshape(3, 4), np.arange(24.0).reshape(2, 3, 4), np.arange(4) * 10,
              np.array([False, True, False]), np.array([[False, False], [True, False]])]
    table = ArrayTable(arrays)
    expected = arrays[0][1] + arrays[1][2, 0] + arrays[2][0, 1, 2] + arrays[3][2] + 1000.0 + 5000.0
    assert _read_and_write(table.rows) == expected
    assert arrays[0][-1] == -1.0 and arrays[1][1, 2] == -2.0 and arrays[2][1, 2, 3] == -3.0
    assert arrays[1][1, 1] == 5.0  # (nothing else written)
    assert table.holds(arrays) and not table.holds([a.copy() for a in arrays]) and not table.holds(arrays[:-1])
    assert not table.rows.flags.writeable


@pytest.mark.parametrize("bad", [np.arange(10.0)[::2], np.zeros((3, 4)).T, np.zeros(3, dtype=np.float32),
                                 np.zeros(3, dtype=np.int32), np.zeros((1, 1, 1, 1)), [1.0, 2.0]])
def test_arrays_a_view_could_misread_are_refused(bad):
    with pytest.raises(ValueError, match="array 1 of the table"):
        ArrayTable([np.zeros(2), bad])


def test_copies_view_their_own_arrays():
    """A deep copy or an unpickled table views its own copies of the arrays (a kernel writing through
    it leaves the original's), and shares arrays as the objects holding it do."""
    arrays = [np.arange(5.0), np.zeros((3, 4)), np.zeros((2, 3, 4)), np.arange(4), np.ones(3, bool),
              np.ones((2, 2), bool)]
    owner = {"table": ArrayTable(arrays), "first": arrays[0]}
    for clone in (copy.deepcopy(owner), pickle.loads(pickle.dumps(owner))):
        table = clone["table"]
        assert table.arrays[0] is clone["first"] and table.arrays[0] is not arrays[0]
        _read_and_write(table.rows)
        assert table.arrays[0][-1] == -1.0 and arrays[0][-1] == 4.0
    assert copy.copy(owner["table"]).holds(arrays)
