"""Arrays are read in place: no copy on the way in, measured on a 4M-triangle mesh."""

from __future__ import annotations

import sys
import tracemalloc

import numpy as np
import pytest

import lodbake

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="peak RSS is reset through /proc/self/clear_refs")

MIB = 1 << 20


def peak_rss_since_reset(work) -> float:
    """Peak resident memory (VmHWM) while `work` runs, above the resident memory before it, in MiB."""

    def status(key):
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) * 1024 for line in f if line.startswith(key))

    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")  # resets VmHWM to the current VmRSS
    before = status("VmRSS:")
    work()
    return (status("VmHWM:") - before) / MIB


@pytest.fixture(scope="module")
def big():
    mesh = lodbake.generate_bumpy_sphere(4_000_000)
    assert mesh.triangle_count >= 3_900_000
    return mesh


def test_big_arrays_are_not_copied_on_the_way_in(big):
    positions, indices = big.positions, big.indices
    size = (positions.nbytes + indices.nbytes) / MIB
    assert size > 65  # 2M vertices x 12 bytes + 4M triangles x 12 bytes: 68.6 MiB
    made = []
    # Making a Mesh checks every value (finite, indices in range) in place: the copy it does not make
    # would show as ~72 MiB more resident memory.
    grown = peak_rss_since_reset(lambda: made.append(lodbake.Mesh(positions, indices)))
    assert grown < 0.1 * size, f"{grown:.1f} MiB for {size:.1f} MiB of arrays"
    assert made[0].positions is positions


def test_simplify_allocates_no_numpy_copy(big):
    # NumPy reports its buffers to tracemalloc; the stage's own memory (Rust) is not traced. A copy of the
    # input made on the Python side (astype, ascontiguousarray) would be ~72 MiB here.
    tracemalloc.start()
    low, report = lodbake.simplify(big.positions, big.indices, target=500)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert report["output_triangles"] <= 500 and low.positions.dtype == np.float32
    assert peak < 1 * MIB, f"{peak / MIB:.2f} MiB traced"
