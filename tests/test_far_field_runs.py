"""The FV far field run in a run folder (``UndexFarField.run(out=...)``, through
``driver.run_solver``) records exactly what the in-memory run records, and a run killed in
its folder and run again resumes to the same record."""
import numpy as np

from hybrid_uwx.fv.undex import CHARGE_RADIUS, analytic_pulse, make_undex_far_field
from hybrid_uwx.io.checkpoint import checkpoint_paths

T_END = 2.0e-5


def _far():
    return make_undex_far_field("spherical1d", 5 * CHARGE_RADIUS, 0.002,
                                analytic_pulse(5 * CHARGE_RADIUS), subdivisions=0)


def test_a_folder_run_records_what_the_memory_run_records_and_resumes(tmp_path):
    memory = _far()
    t, p = memory.run(T_END)
    folder = _far()
    t_folder, p_folder = folder.run(T_END, out=tmp_path / "run")
    np.testing.assert_array_equal(t_folder, t)
    np.testing.assert_array_equal(p_folder, p)
    assert folder.gauge_metrics() == memory.gauge_metrics()
    # an interrupted run: keep only its step-0 checkpoint and the rows up to it, rerun
    for path in checkpoint_paths(tmp_path / "run")[1:]:
        path.unlink()
    interrupted = tmp_path / "interrupted"
    (tmp_path / "run").rename(interrupted)
    again = _far()
    t_again, p_again = again.run(T_END, out=interrupted)
    np.testing.assert_array_equal(t_again, t)
    np.testing.assert_array_equal(p_again, p)
