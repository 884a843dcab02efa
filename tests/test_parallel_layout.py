"""The block decomposition of ``hybrid_uwx.parallel`` without MPI: blocks tile the grid
once, neighbours pair up, a block's mesh is a slice of the global one, and a single
process never imports mpi4py."""
import os
import subprocess
import sys

import numpy as np
import pytest

from hybrid_uwx.errors import UserError
from hybrid_uwx.fv.mesh import NG, StructuredMesh, focused_edges
from hybrid_uwx.parallel.decomposition import Layout, block_mesh, choose_blocks


@pytest.mark.parametrize("shape, ranks", [((400, 1, 1), 3), ((51, 51, 1), 4),
                                          ((9, 12, 6), 6), ((10, 7, 1), 2)])
def test_blocks_tile_the_grid_once_with_lengths_within_one(shape, ranks):
    ndim = sum(n > 1 for n in shape)
    layout = Layout(shape, choose_blocks(shape, ndim, ranks), (False, False, False))
    covered = np.zeros(shape, dtype=int)
    for rank in range(ranks):
        start, stop = layout.bounds(rank)
        covered[tuple(slice(a, b) for a, b in zip(start, stop))] += 1
        assert np.all(stop - start >= np.minimum(NG, shape))
    assert np.all(covered == 1)
    for d in range(3):
        lengths = {int(np.diff(layout.bounds(r), axis=0)[0][d]) for r in range(ranks)}
        assert max(lengths) - min(lengths) <= 1


def test_the_split_cuts_the_fewest_face_cells():
    # 3 ranks on 40 x 10: three runs along axis 0 (2 x 10 face cells), not along axis 1
    assert choose_blocks((40, 10, 1), 2, 3) == (3, 1, 1)
    assert choose_blocks((10, 40, 1), 2, 3) == (1, 3, 1)
    assert choose_blocks((16, 16, 16), 3, 8) == (2, 2, 2)


def test_too_many_ranks_for_the_grid_is_a_user_error():
    with pytest.raises(UserError, match="4 MPI ranks are too many"):
        choose_blocks((10, 1, 1), 1, 4)


def test_neighbours_pair_up_and_a_periodic_axis_wraps():
    layout = Layout((12, 9, 1), (3, 1, 1), (True, False, False))
    for rank in range(3):
        high = layout.neighbour(rank, 0, 1)
        assert layout.neighbour(high, 0, 0) == rank
        assert layout.neighbour(rank, 1, 0) is None
    assert layout.neighbour(0, 0, 0) == 2
    walls = Layout((12, 9, 1), (3, 1, 1), (False, False, False))
    assert walls.neighbour(0, 0, 0) is None and walls.neighbour(2, 0, 1) is None


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
def test_a_block_mesh_is_the_slice_of_the_global_mesh_ghosts_included(geometry):
    edges = [focused_edges(0.0, 1.0, 0.3, 0.6, 0.02, 1.1), np.linspace(0.0, 2.0, 31)]
    mesh = StructuredMesh(geometry, edges)
    start, stop = np.array([5, 10, 0]), np.array([17, 21, 1])
    block = block_mesh(mesh, start, stop)
    assert block.shape == (12, 11, 1)
    for d in range(2):
        span = slice(start[d], start[d] + block.full_shape[d])
        assert np.array_equal(block.centres[d], mesh.centres[d][span])
        assert np.array_equal(block.width[d, :block.full_shape[d]], mesh.width[d, span])
        assert np.array_equal(block.vol[d, :block.full_shape[d]], mesh.vol[d, span])
        for normal in range(3):
            assert np.array_equal(block.area[3 * normal + d, :block.full_shape[d]],
                                  mesh.area[3 * normal + d, span])


def test_a_single_process_never_imports_mpi4py():
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("PMI_", "PMIX_", "OMPI_", "MPI_LOCAL", "HYBRID_UWX_MPI"))}
    code = ("import sys; import hybrid_uwx.cli, hybrid_uwx.driver; "
            "from hybrid_uwx.parallel import world; "
            "from hybrid_uwx.parallel.split import distribute; "
            "assert world() is None and distribute('solver') == 'solver'; "
            "assert 'mpi4py' not in sys.modules, 'mpi4py imported'")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
