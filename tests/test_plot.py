"""cosim.io.plot: figures of synthetic run folders, panel choice, robustness."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.image import imread

from cosim.io.output import ResultsWriter, read_results, write_summary, SUMMARY_KEYS
from cosim.io.plot import (panels_for, plot_runs, snapshots_figure,
                        time_histories_figure)
from cosim.validation.references import martin_moyce
from cosim.io.snapshots import SnapshotSeries

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _run(directory, case="wedge", steps=20, arch=True, sensors=("p1", "p2"), status="completed",
         front_width=None, snapshots=0, positions=None, frames=None, frame_positions=None):
    directory.mkdir(parents=True)
    with ResultsWriter(directory / "results.h5", case, "", "0.1") as w:
        for i in range(steps):
            t = 1e-3 * i
            row = {"time": t, "body/acceleration": -9.81 + np.sin(300 * t),
                   "body/force": 50 * t, "fluid/cg_iterations": 30 + i % 3,
                   "coupling/iterations": 2 + i % 4, "coupling/residual": 10.0 ** (-6 - i % 3)}
            if arch:
                row |= {"arch/force": 20 * t, "arch/deflection": 1e-4 * t, "arch/stress": 1e6 * t}
            if sensors:
                row["sensors/pressure"] = 1e3 * (1 + np.arange(len(sensors))) * t
            if front_width is not None:
                row["fluid/front"] = front_width * (1 + t)
            w.append(row)
        if sensors:
            attrs = {"names": list(sensors)}
            if positions is not None:
                attrs["positions"] = np.asarray(positions, dtype=float)
            if frames is not None:  # as cosim.scene.Scene.annotate writes them
                attrs["frames"] = list(frames)
                attrs["frame_positions"] = np.asarray(frame_positions, dtype=float)
            w.set_attrs("sensors/pressure", **attrs)
        if front_width is not None:
            w.set_attrs("fluid/front", column_width=front_width)
    summary = dict.fromkeys(SUMMARY_KEYS) | {"case": case, "steps": steps, "status": status}
    write_summary(directory / "summary.json", summary)
    if snapshots:
        series = SnapshotSeries(directory)
        rng = np.random.default_rng(0)
        for k in range(snapshots):
            n = 60
            xy = rng.random((n, 2)) * [1.0, 0.5]
            series.write(0.01 * k, xy, velocity=np.zeros((n, 2)), pressure=1e3 * xy[:, 1] * k,
                         kind=np.arange(n) % 3, free_surface=xy[:, 1] > 0.4,
                         number_density=np.ones(n))
    return directory


def _is_png(path):
    assert path.read_bytes()[:8] == PNG_MAGIC
    image = imread(path)
    assert image.shape[0] > 100 and image.shape[1] > 100


def test_panels_skip_absent_datasets(tmp_path):
    full = read_results(_run(tmp_path / "a", front_width=0.2) / "results.h5")
    bare = read_results(_run(tmp_path / "b", arch=False, sensors=()) / "results.h5")
    assert panels_for([bare]) == ["body/acceleration", "body/force", "fluid/cg_iterations"]
    assert panels_for([bare, full]) == [
        "body/acceleration", "body/force", "arch/force", "arch/deflection", "arch/stress",
        "sensors/pressure[p1]", "sensors/pressure[p2]", "fluid/front", "fluid/cg_iterations"]


def test_all_figures_written(tmp_path):
    run = _run(tmp_path / "run", snapshots=8, front_width=0.2)
    paths = plot_runs([run])
    assert [p.name for p in paths] == ["time_histories.png", "coupling.png", "snapshots.png"]
    assert all(p.parent == run / "plots" for p in paths)
    for p in paths:
        _is_png(p)


def test_overlay_runs_of_different_lengths(tmp_path):
    long = _run(tmp_path / "x" / "wedge", steps=30)
    short = _run(tmp_path / "y" / "wedge", steps=1, arch=False, sensors=("p1", "p3", "p4"),
                 status="fault")
    out = tmp_path / "figs"
    paths = plot_runs([long, short], out_dir=out)
    assert {p.name for p in paths} == {"time_histories.png", "coupling.png"}
    for p in paths:
        assert p.parent == out
        _is_png(p)
    sensors = [p for p in panels_for([read_results(d / "results.h5") for d in (long, short)])
               if p.startswith("sensors")]
    assert sensors == [f"sensors/pressure[{n}]" for n in ("p1", "p2", "p3", "p4")]


def test_labels(tmp_path):
    from cosim.io.plot import _labels
    dirs = [_run(tmp_path / "r1", case="wedge"), _run(tmp_path / "r2", case="wedge", status="fault"),
            _run(tmp_path / "r3", case="cyl")]
    res = [read_results(d / "results.h5") for d in dirs]
    summ = [{"status": "completed"}, {"status": "fault"}, {}]
    assert _labels(dirs, res, summ) == ["wedge (r1)", "wedge (r2) (stopped)", "cyl"]


def test_missing_results_names_folder(tmp_path):
    good = _run(tmp_path / "good")
    (tmp_path / "empty_run").mkdir()
    with pytest.raises(FileNotFoundError, match="empty_run"):
        plot_runs([good, tmp_path / "empty_run"])


def test_labels_of_same_named_folders(tmp_path):
    from cosim.io.plot import _labels
    dirs = [_run(tmp_path / "x" / "wedge"), _run(tmp_path / "y" / "wedge")]
    res = [read_results(d / "results.h5") for d in dirs]
    assert _labels(dirs, res, [{}, {"status": "fault"}]) == ["wedge (x/wedge)",
                                                             "wedge (y/wedge) (stopped)"]


def _figure(dirs):
    results = [read_results(d / "results.h5") for d in dirs]
    panels = panels_for(results)
    fig = time_histories_figure(panels, results, [d.name for d in dirs])
    return dict(zip(panels, fig.axes))


def test_sensor_panels_give_position_and_force_is_named(tmp_path):
    run = _run(tmp_path / "run", sensors=("p1", "p2"), positions=[(0.02, 0.0115), (-0.1, 0.05)])
    axes = _figure([run])
    assert axes["sensors/pressure[p1]"].get_ylabel() == "pressure p1 (kPa)\nat x = 0.02, y = 0.0115 m"
    assert axes["sensors/pressure[p2]"].get_ylabel() == "pressure p2 (kPa)\nat x = -0.1, y = 0.05 m"
    force = axes["body/force"].get_ylabel()
    assert "vertical water force on the body" in force and force.endswith("(N/m)")


def test_sensor_panel_without_positions_keeps_the_name(tmp_path):
    axes = _figure([_run(tmp_path / "run", sensors=("p1",))])
    assert axes["sensors/pressure[p1]"].get_ylabel() == "pressure p1 (kPa)"


def test_runs_share_a_sensor_panel_only_at_the_same_place(tmp_path):
    """Overlaid runs: p1 on the hull at the same body-frame point is one panel even where the
    keel started elsewhere (another gap: another tank position); p1 at another hull point, or a
    tank sensor p1, is a panel of its own, labelled with its position and frame."""
    keel = [(0.77, 0.6445)]
    a = _run(tmp_path / "a", sensors=("p1",), positions=keel, frames=["body"],
             frame_positions=[(0.02, 0.0115)])
    b = _run(tmp_path / "b", sensors=("p1",), positions=[(0.77, 0.6545)], frames=["body"],
             frame_positions=[(0.02, 0.0115)])
    c = _run(tmp_path / "c", sensors=("p1",), positions=[(0.81, 0.6676)], frames=["body"],
             frame_positions=[(0.06, 0.0346)])
    d = _run(tmp_path / "d", sensors=("p1",), positions=keel, frames=["tank"],
             frame_positions=keel)
    e = _run(tmp_path / "e", sensors=("p1",), positions=[(0.77, 0.6445 + 5e-7)], frames=["body"],
             frame_positions=[(0.02, 0.0115 + 5e-7)])   # within SAME_PLACE = 1e-6 m of a's
    axes = _figure([a, b, c, d, e])
    sensor_axes = {k: ax for k, ax in axes.items() if k.startswith("sensors")}
    assert list(sensor_axes) == ["sensors/pressure[p1]", "sensors/pressure[p1@2]",
                                 "sensors/pressure[p1@3]"]
    labels = [ax.get_ylabel() for ax in sensor_axes.values()]
    assert labels == ["pressure p1 (kPa)\nat x = 0.02, y = 0.0115 m (body frame)",
                      "pressure p1 (kPa)\nat x = 0.06, y = 0.0346 m (body frame)",
                      "pressure p1 (kPa)\nat x = 0.77, y = 0.6445 m (tank frame)"]
    runs = [[ln.get_label() for ln in ax.get_lines()] for ax in sensor_axes.values()]
    assert runs == [["a", "b", "e"], ["c"], ["d"]]


def test_runs_without_frames_share_a_panel_at_the_same_tank_position(tmp_path):
    old = [_run(tmp_path / n, sensors=("p1", "p2"), positions=[(0.5, 0.0), xy])
           for n, xy in (("x", (1.0, 0.05)), ("y", (1.0, 0.05)), ("z", (1.0, 0.1)))]
    axes = _figure(old)
    assert [k for k in axes if k.startswith("sensors")] == [
        "sensors/pressure[p1]", "sensors/pressure[p2]", "sensors/pressure[p2@2]"]
    assert len(axes["sensors/pressure[p1]"].get_lines()) == 3
    assert len(axes["sensors/pressure[p2]"].get_lines()) == 2
    assert axes["sensors/pressure[p2@2]"].get_ylabel() == "pressure p2 (kPa)\nat x = 1, y = 0.1 m"


def test_dam_break_front_overlays_martin_moyce(tmp_path):
    from cosim.validation.references import DAM_BREAK_FRONTS, dam_break_front

    MARTIN_MOYCE_LABEL = DAM_BREAK_FRONTS["martin_moyce"][1]
    a = 0.146
    run = _run(tmp_path / "db", steps=400, front_width=a)  # t to 0.399 s: T = 0.399 sqrt(2g/a) = 4.6
    ax = _figure([run])["fluid/front"]
    assert ax.get_xlabel() == r"$T = t\sqrt{2g/a}$"
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == MARTIN_MOYCE_LABEL]
    T, Z = martin_moyce()
    t_end = 0.399 * np.sqrt(2 * 9.81 / a)
    keep = T <= t_end
    assert 3 < keep.sum() < len(T)
    np.testing.assert_allclose(line.get_xdata(), T[keep])
    np.testing.assert_allclose(line.get_ydata(), Z[keep])
    assert MARTIN_MOYCE_LABEL not in [ln.get_label() for ln in _figure([_run(tmp_path / "w")])
                                      ["body/force"].get_lines()]
    # every shipped series is drawn, each under its own label, within the run's time range
    drawn = {ln.get_label(): ln for ln in ax.get_lines()}
    for name, (_, label) in DAM_BREAK_FRONTS.items():
        T, _ = dam_break_front(name)
        assert np.array_equal(drawn[label].get_xdata(), T[T <= t_end]), name


def _tank(width=1.0, height=0.6, l0=0.01):
    """Wall particles of an open box: floor and two side walls, m."""
    xs = np.arange(-l0, width + 1.5 * l0, l0)
    ys = np.arange(0.0, height + 0.5 * l0, l0)
    return np.vstack([np.column_stack([xs, np.full_like(xs, -l0)]),
                      np.column_stack([np.full_like(ys, -l0), ys]),
                      np.column_stack([np.full_like(ys, width + l0), ys])])


def _snapshot_run(directory, body_speed=0.0, slam=0.0, spray=None, l0=0.01, wall_slam=0.0):
    """One snapshot: water 0.5 m deep (hydrostatic) in a 1 m tank, a moving flat body bottom
    resting on the water at x 0.4-0.6 m, the few particles under it at `slam` Pa, the body's
    middle wall particles at `wall_slam` Pa."""
    x, y = np.meshgrid(np.arange(0.5 * l0, 1.0, l0), np.arange(0.5 * l0, 0.5, l0))
    fluid = np.column_stack([x.ravel(), y.ravel()])
    p = 1000 * 9.81 * (0.5 - fluid[:, 1])
    under = (np.abs(fluid[:, 0] - 0.5) < 0.02) & (fluid[:, 1] > 0.5 - 1.5 * l0)
    p[under] = slam
    if spray is not None:
        fluid = np.vstack([fluid, spray])
        p = np.append(p, 0.0)
    walls = _tank(l0=l0)
    bx = np.arange(0.4, 0.6 + 0.5 * l0, l0)
    body = np.column_stack([bx, np.full_like(bx, 0.5 + 0.5 * l0)])
    pts = np.vstack([fluid, walls, body])
    n_f, n_w, n_b = len(fluid), len(walls), len(body)
    kind = np.r_[np.zeros(n_f, int), np.ones(n_w + n_b, int)]
    velocity = np.zeros((len(pts), 2))
    velocity[n_f + n_w:, 1] = -body_speed
    p_body = np.where(np.abs(bx - 0.5) < 0.025, wall_slam, 0.0)
    series = SnapshotSeries(directory)
    series.write(0.0, pts, velocity=velocity, pressure=np.r_[p, np.zeros(n_w), p_body], kind=kind,
                 free_surface=np.zeros(len(pts), bool), number_density=np.ones(len(pts)))
    return directory / "particles.xdmf", under.sum(), n_f


def test_snapshot_colours_show_slam_pressure_at_the_keel(tmp_path):
    xdmf, n_slam, n_fluid = _snapshot_run(tmp_path / "slam", body_speed=1.7, slam=40e3)
    assert n_slam / n_fluid < 0.005  # fewer than the 0.5 % a bulk percentile would clip
    fig = snapshots_figure(xdmf, "slam")
    norm = _coloured(fig.axes[0])[0].norm  # the fluid's
    hydro_top = 1000 * 9.81 * 0.5 * 1e-3
    assert norm(40.0) > 0.95 and norm(30.0) < norm(40.0)  # slam shown, its range resolved
    assert norm(0.5 * hydro_top) < norm(hydro_top) < 0.6  # hydrostatics keeps its own range
    assert "two slopes" in fig.axes[-1].get_ylabel()


def _coloured(ax):
    """The scatter collections of an axis that are coloured by a value (pressure)."""
    return [c for c in ax.collections if c.get_array() is not None]


def test_snapshot_colours_the_body_wall_by_pressure(tmp_path):
    # the load sits on the body's wall particles: the slam there alone sets the upper slope
    xdmf, _, _ = _snapshot_run(tmp_path / "wall", body_speed=1.7, wall_slam=20e3)
    ax = snapshots_figure(xdmf, "wall").axes[0]
    fluid, body = _coloured(ax)
    assert list(np.sort(np.asarray(body.get_array()))[-5:]) == pytest.approx([20.0] * 5)
    assert body.norm is fluid.norm and body.norm(20.0) > 0.95
    assert fluid.norm(1000 * 9.81 * 0.5 * 1e-3) < 0.6
    tank = [c for c in ax.collections if c.get_array() is None and len(c.get_offsets())]
    assert all(len(c.get_offsets()) != 21 for c in tank)  # the 21 body particles are not grey


def test_snapshot_colours_of_still_water_are_linear(tmp_path):
    xdmf, _, _ = _snapshot_run(tmp_path / "still", body_speed=0.0, slam=40e3)  # body at rest
    norm = _coloured(snapshots_figure(xdmf, "still").axes[0])[0].norm
    assert norm(1000 * 9.81 * 0.5 * 1e-3) == pytest.approx(1.0, abs=0.02)


def test_snapshot_axes_stay_on_the_tank_despite_spray(tmp_path):
    xdmf, _, _ = _snapshot_run(tmp_path / "spray", spray=[(0.3, 1.9)])  # tank 0.6 m high
    ax = snapshots_figure(xdmf, "spray").axes[0]
    assert ax.get_ylim()[1] < 0.7 and ax.get_xlim()[1] < 1.1
    assert ax.get_ylim()[0] < -0.005 and ax.get_xlim()[0] < -0.005  # the walls stay in view


def test_each_panel_of_a_run_with_several_gets_its_own_line(tmp_path):
    # issue 20: panel/<name>/* beside arch/* (their mean); one panel adds nothing (arch/* is it)
    def run(directory, names):
        directory.mkdir(parents=True)
        with ResultsWriter(directory / "results.h5", "panels", "", "0.1") as w:
            for i in range(10):
                row = {"time": 1e-3 * i, "arch/deflection": 1e-4 * i}
                for k, name in enumerate(names):
                    row |= {f"panel/{name}/deflection": 1e-4 * i * (k + 1),
                            f"panel/{name}/force": 10.0 * i}
                w.append(row)
        return directory

    two, one = run(tmp_path / "two", ["A", "B"]), run(tmp_path / "one", ["wetdeck"])
    results = [read_results(two / "results.h5"), read_results(one / "results.h5")]
    assert results[0]["panel/B/deflection@units"] == "m"
    assert panels_for(results) == ["arch/deflection", "panel/*/force", "panel/*/deflection"]
    assert panels_for(results[1:]) == ["arch/deflection"]
    fig = time_histories_figure(["panel/*/deflection"], results, ["two", "one"])
    lines = fig.axes[0].get_lines()
    assert [ln.get_label() for ln in lines] == ["two: A", "two: B", "one: wetdeck"]
    np.testing.assert_allclose(lines[1].get_ydata(), 2e-1 * np.arange(10))  # mm
