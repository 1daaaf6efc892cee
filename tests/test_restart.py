"""Restart checkpoints (issue 8): a run split in two equals the uninterrupted run bit for bit."""

import json
import time

import numpy as np
import pytest

from cosim.io.checkpoint import config_difference, list_checkpoints, read_checkpoint, KEEP
from cosim.cli import main
from cosim.config import load_case
from cosim.io.output import read_results
from cosim.runner import run_case
from cosim.io.snapshots import SnapshotSeries

# coarse trimaran drops: ~30 coupled steps in about a second
SMALL = ["--set", "fluid.spacing=0.02", "--set", "case.end_time=0.012",
         "--set", "output.checkpoint_interval=0.002", "--set", "output.snapshot_interval=0.002"]


def _overrides(extra=()):
    return [SMALL[i + 1] for i in range(0, len(SMALL), 2)] + list(extra)


def _same_results(a_dir, b_dir):
    a, b = read_results(a_dir / "results.h5"), read_results(b_dir / "results.h5")
    assert a.keys() == b.keys()
    for key in a:
        if key == "timing/wall" or key.startswith("@"):
            continue
        assert np.array_equal(a[key], b[key], equal_nan=np.asarray(a[key]).dtype.kind == "f"), key
    return a


def _same_summary(a_dir, b_dir):
    a = json.loads((a_dir / "summary.json").read_text())
    b = json.loads((b_dir / "summary.json").read_text())
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b


@pytest.mark.parametrize("case, extra", [
    ("trimaran_rigid", ()),                                            # Aitken: w_prev carries
    ("trimaran_soft1", ("coupling.acceleration=iqn-ils",)),            # IQN-ILS: reused columns
    ("trimaran_soft1", ("structure.membrane=true",)),                  # Newton in each step
    ("dam_break", ("fluid.spacing=0.0146", "case.end_time=0.3")),      # fluid only, front history
])
def test_split_run_equals_uninterrupted_run_bitwise(tmp_path, case, extra):
    cfg = load_case(case, _overrides(extra))
    whole, split = tmp_path / "whole", tmp_path / "split"
    run_case(cfg, out=whole, quiet=True)
    first = run_case(cfg, out=split, quiet=True, max_steps=13)
    assert first["status"] == "stopped" and first["steps"] == 13
    summary = run_case(cfg, quiet=True, restart=split)
    assert summary["status"] == "completed"
    results = _same_results(whole, split)
    assert len(results["time"]) == summary["steps"] > 13
    _same_summary(whole, split)
    assert SnapshotSeries.resume(split, np.inf).times == SnapshotSeries.resume(whole, np.inf).times
    assert len(list_checkpoints(split)) == KEEP
    if case == "dam_break":  # the front error of the summary needs the whole front history
        assert "front_rms_raw" in summary and "front_rms_koshizuka_oka_mps" in summary


def test_restart_from_an_older_checkpoint_truncates_the_rows(tmp_path):
    """A run killed after its last checkpoint: the rows after it are dropped and recomputed."""
    cfg = load_case("trimaran_rigid", _overrides())
    whole, split = tmp_path / "whole", tmp_path / "split"
    run_case(cfg, out=whole, quiet=True)
    run_case(cfg, out=split, quiet=True, max_steps=17)
    newest = list_checkpoints(split)[-1]
    older = read_checkpoint(list_checkpoints(split)[0])
    newest.unlink()  # as if the run had died between two checkpoints
    assert older["rows"] < 17
    run_case(cfg, quiet=True, restart=split)
    _same_results(whole, split)
    _same_summary(whole, split)


def test_checkpoint_holds_every_component(tmp_path):
    cfg = load_case("trimaran_rigid", _overrides())
    run_case(cfg, out=tmp_path / "r", quiet=True, max_steps=9)
    state = read_checkpoint(list_checkpoints(tmp_path / "r")[-1])
    assert state["rows"] == 9 and state["runner"]["steps"] == 9
    assert state["config"] == cfg.text
    scene = state["scene"]
    assert set(scene["fluid"]["particles"]) >= {"x", "y", "u", "v", "p"}
    assert {"surface", "n", "stats", "step"} <= set(scene["fluid"])
    assert {"d", "v", "a", "time"} <= set(scene["structure"])
    # the case's IQN-ILS keeps its past steps' residual and displacement differences
    assert scene["scheme"]["steps"] == 9 and scene["scheme"]["accelerator"]["past"]


def test_cli_restart_extends_end_time_and_refuses_another_case(tmp_path, capsys):
    out = str(tmp_path / "r")
    assert main(["run", "trimaran_rigid", "--out", out, "--quiet", *SMALL]) == 0
    assert capsys.readouterr().err.startswith("cosim: trimaran_rigid: 36 steps to t = 0.012 s")
    assert main(["run", "trimaran_rigid", "--restart", out, "--quiet", *SMALL,
                 "--set", "fluid.cfl=0.1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "fluid.cfl" in err and "checkpointed" in err
    assert main(["run", "trimaran_rigid", "--restart", out, "--quiet", *SMALL]) == 2
    assert "case.end_time" in capsys.readouterr().err  # nothing left to run
    assert main(["run", "trimaran_rigid", "--restart", out, "--quiet", *SMALL,
                 "--set", "case.end_time=0.016"]) == 0
    results = read_results(tmp_path / "r" / "results.h5")
    assert results["time"][-1] == pytest.approx(0.016)
    assert np.all(np.diff(results["time"]) > 0)
    assert "end_time = 0.016" in results["@config"]


def test_restart_without_checkpoints_exits_2(tmp_path, capsys):
    out = str(tmp_path / "r")
    off = ["--set", "fluid.spacing=0.02", "--set", "output.checkpoint_interval=0"]
    assert main(["run", "trimaran_rigid", "--out", out, "--quiet", "--max-steps", "2", *off]) == 0
    capsys.readouterr()
    for argv in (["run", "trimaran_rigid", "--restart", out, *off], ["run", "--restart", out]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--restart" in err and "checkpoint_interval" in err


def test_restart_alone_continues_the_run_bitwise_with_default_checkpoints(tmp_path, capsys):
    """`cosim run --restart DIR` needs neither the case nor its --set again (issue 18)."""
    small = SMALL[:4]  # the default checkpoints: a quarter of the run, and at its end
    whole, split = tmp_path / "whole", tmp_path / "split"
    assert main(["run", "trimaran_rigid", "--out", str(whole), "--quiet", *small]) == 0
    times = [read_checkpoint(p)["scene"]["time"] for p in list_checkpoints(whole)]
    steps = read_results(whole / "results.h5")["time"]
    # the checkpoints kept: the first step at or after 3/4 of end_time = 0.012 s, and the end
    assert times == [steps[np.searchsorted(steps, 0.009 - 1e-12)], pytest.approx(0.012)]
    assert main(["run", "trimaran_rigid", "--out", str(split), "--quiet", "--max-steps", "13",
                 *small]) == 0
    assert main(["run", "--restart", str(split), "--quiet"]) == 0
    _same_results(whole, split)
    _same_summary(whole, split)
    capsys.readouterr()
    assert main(["run", "--restart", str(split), "--set", "fluid.cfl=0.1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "fluid.cfl" in err and "case.end_time" in err
    assert main(["run", "--restart", str(split), "--quiet", "--set", "case.end_time=0.014"]) == 0
    assert read_results(split / "results.h5")["time"][-1] == pytest.approx(0.014)


def test_config_difference_names_the_key():
    a = 'case.name = "x"\n[fluid]\nspacing = 0.02\n[[tank.water]]\nx = 0.0\n'
    assert config_difference(a, a) is None
    assert config_difference(a, a.replace("0.02", "0.03"))[0] == "fluid.spacing"
    assert config_difference(a, a.replace("x = 0.0", "x = 0.1"))[0] == "tank.water[0].x"
    assert config_difference('[case]\nend_time = 1.0\n', '[case]\nend_time = 2.0\n') is None


def _timed_run(cfg, **kwargs):
    start = time.perf_counter()
    summary = run_case(cfg, quiet=True, **kwargs)
    return summary, time.perf_counter() - start


def test_wall_time_with_checkpoints_and_restart_is_the_measured_one(tmp_path):
    """Each checkpoint once added the elapsed time again (issue 18: 5.5 s reported as 10.5 s)."""
    import cosim.scene  # noqa: F401  (imported before the clock: the test times run_case alone)

    cfg = load_case("trimaran_rigid", _overrides())
    summary, measured = _timed_run(cfg, out=tmp_path / "whole")
    assert len(list_checkpoints(tmp_path / "whole")) == KEEP  # 6 checkpoints were written
    assert summary["wall_time_s"] == pytest.approx(measured, rel=0.1)
    first, measured_first = _timed_run(cfg, out=tmp_path / "split", max_steps=13)
    assert first["wall_time_s"] == pytest.approx(measured_first, rel=0.1)
    second, measured_second = _timed_run(cfg, restart=tmp_path / "split")
    assert second["status"] == "completed"
    assert second["wall_time_s"] == pytest.approx(measured_first + measured_second, rel=0.1)
