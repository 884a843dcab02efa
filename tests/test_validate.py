"""``hybrid-uwx validate`` on a tiny mode: the report's shape, its exit code, and the
independent references it carries (1D reference against Zamyshlyaev)."""
import json

import numpy as np
import pytest

from hybrid_uwx import cli, validate
from hybrid_uwx.io.case import load_case
from hybrid_uwx.io.gauges import read_gauges
from hybrid_uwx.io.shock_metrics import shock_metrics


def test_validate_reports_every_gauge_and_exits_by_its_checks(tmp_path, monkeypatch, capsys):
    # coarsest spacings the cases accept (dx = r0 / 2, which needs a larger ball), to the
    # 9 r0 arrival
    tiny = validate.Mode(axisym_dx=0.009, sph3d_dx=0.009, size=0.46, axisym_size=0.46,
                         t_end=8.5e-5, reference_dx=4e-4)
    monkeypatch.setitem(validate.MODES, "quick", tiny)
    report_file = tmp_path / "report.json"
    code = cli.main(["validate", "--quick", "--out", str(tmp_path / "runs"), "--json",
                     str(report_file), "--plots", str(tmp_path / "plots"), "--quiet"])
    text = capsys.readouterr().out
    report = json.loads(report_file.read_text())
    assert code == (0 if report["pass"] else 1)
    assert text.splitlines()[-1].endswith("checks passed") == report["pass"]
    assert [g["r_over_r0"] for g in report["gauges"]] == [7.0, 9.0]
    for g in report["gauges"]:
        for source in ("axisym", "sph3d", "reference_1d", "zamyshlyaev"):
            assert np.isfinite(g[source]["peak_pa"]) and g[source]["peak_pa"] > 0
        # the 1D reference against the empirical law (independent of the SPH code)
        assert abs(g["reference_1d"]["peak_pa"] / g["zamyshlyaev"]["peak_pa"] - 1) < 0.10
    for name in ("axisym", "sph3d", "reference_1d"):
        assert report["cost"][name]["wall_s"] > 0
    assert report["cost"]["sph3d"]["n_particles"] > report["cost"]["axisym_matching"]["n_particles"]
    # the short like-for-like run is timed as the median of repeated runs, which give the
    # same records byte for byte (same inputs, same thread count)
    matching = report["cost"]["axisym_matching"]
    assert len(matching["wall_s_runs"]) == validate.TIMING_REPEATS >= 3
    assert matching["wall_s"] == pytest.approx(float(np.median(matching["wall_s_runs"])))
    first = (tmp_path / "runs" / "axisym_matching" / "gauges.csv").read_bytes()
    for k in range(1, validate.TIMING_REPEATS):
        again = tmp_path / "runs" / f"axisym_matching_timing{k}" / "gauges.csv"
        assert again.read_bytes() == first
    assert all(c["pass"] == (abs(c["value"]) <= c["tolerance"]) for c in report["checks"]
               if not c["name"].startswith("cost") and "spread" not in c["name"])
    # the axisymmetric entry is the mean over its gauge directions, as recorded on disk
    times, table = read_gauges(tmp_path / "runs" / "axisym" / "gauges.csv")
    peaks = [shock_metrics(times, table[f"{d}_7r0_pressure_pa"])["peak_pa"] for d in "zrd"]
    assert report["gauges"][0]["axisym"]["peak_pa"] == pytest.approx(np.mean(peaks), rel=1e-9)
    # the checked impulse: every record for the 1D reference's 5 theta after its own arrival
    window = report["gauges"][0]["common_window_s"]
    assert window == pytest.approx(5.0 * report["gauges"][0]["reference_1d"]["theta_s"])
    common = [shock_metrics(times, table[f"{d}_7r0_pressure_pa"], window_s=window)["impulse_pa_s"]
              for d in "zrd"]
    assert report["gauges"][0]["axisym"]["impulse_common_pa_s"] == pytest.approx(
        np.mean(common), rel=1e-9)
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["validate_7r0.png",
                                                                     "validate_9r0.png"]


def test_validate_rejects_an_unwritable_json_path(tmp_path, capsys):
    code = cli.main(["validate", "--json", str(tmp_path / "missing" / "r.json")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--json" in err[0]


def test_validate_refuses_a_run_folder_of_another_case(tmp_path, capsys):
    """A run left in --out by another spacing is neither reused nor overwritten: one line
    naming --out and the folder, exit code 2."""
    folder = tmp_path / "runs" / "axisym"
    folder.mkdir(parents=True)
    other = load_case("undex-axisym", ["dx=0.003"])
    (folder / "case.toml").write_text(other.to_toml())
    code = cli.main(["validate", "--quick", "--out", str(tmp_path / "runs"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and "--out" in err[0] and str(folder) in err[0]
    assert sorted(p.name for p in folder.iterdir()) == ["case.toml"]


def test_validate_runs_the_1d_reference_again_for_other_settings(tmp_path):
    """The cached 1D reference is reused only for the cell size, end time and gauges it was
    run for."""
    short = validate.Mode(axisym_dx=0.009, sph3d_dx=0.009, size=0.46, axisym_size=0.46,
                          t_end=2e-5, reference_dx=4e-4)
    longer = validate.Mode(axisym_dx=0.009, sph3d_dx=0.009, size=0.46, axisym_size=0.46,
                           t_end=3e-5, reference_dx=4e-4)
    t_short, _, wall_short, _ = validate._reference(short, tmp_path)
    t_again, _, wall_again, _ = validate._reference(short, tmp_path)
    assert wall_again == wall_short   # read from the cache, not run again
    np.testing.assert_array_equal(t_again, t_short)
    t_longer = validate._reference(longer, tmp_path)[0]
    assert t_short[-1] == pytest.approx(2e-5) and t_longer[-1] == pytest.approx(3e-5)
