"""Figures worth printing: checked by their artists (legend entries, markers, separators,
labels), not by file size."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from robota_teach.core.robota.events import ActuatorChanged, SensorChanged, SoundPlayed  # noqa: E402
from robota_teach.sim.khepera.plot import bumps, draw_run  # noqa: E402
from robota_teach.sim.khepera.world import Pose, WorldObject, WorldSpec  # noqa: E402
from robota_teach.sim.robota.plots import Bar, bars_of, draw_network, draw_timeline  # noqa: E402


def legend_labels(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def line_labelled(ax, label: str):
    return next(line for line in ax.get_lines() if line.get_label() == label)


@pytest.fixture
def world() -> tuple[WorldSpec, WorldSpec]:
    start = WorldSpec(60.0, 40.0, Pose(10, 10, 0), lamp=(50.0, 30.0), lamp_on=True,
                      objects=(WorldObject("p1", "plastic", 20, 20),
                               WorldObject("c1", "copper", 40, 10)))
    end = WorldSpec(60.0, 40.0, Pose(10, 10, 0), lamp=(50.0, 30.0), lamp_on=True,
                    objects=(WorldObject("p1", "plastic", 30, 25),
                             WorldObject("c1", "copper", 40, 10)))
    return start, end


def test_a_path_marks_start_end_every_collision_and_time(world) -> None:
    start, end = world
    path = [Pose(10 + i, 10, 0) for i in range(7)]
    primitives = ["forward", "forward", "forward", "turn_left", "forward", "raise_arm"]
    blocked = [False, True, True, False, True, False]  # bumps at steps 1 and 4
    ticks = [0, 3, 6, 9, 12, 15, 18]
    fig = draw_run(end, path, start=start, ticks=ticks, primitives=primitives, blocked=blocked,
                   title="k1.run1: Wander, ticks 0-18 (0.9 s)")
    ax = fig.axes[0]
    labels = legend_labels(ax)
    assert {"start", "end", "collision (2)", "lamp on", "object's starting place"} <= set(labels)
    assert "plastic object, where it ended" in labels
    hits = line_labelled(ax, "collision (2)")
    assert list(hits.get_xdata()) == [12, 15] and list(hits.get_ydata()) == [10, 10]
    assert list(line_labelled(ax, "start").get_xdata()) == [10]
    assert list(line_labelled(ax, "end").get_xdata()) == [16]
    lines = next(c for c in ax.collections if isinstance(c, LineCollection))
    assert np.allclose(lines.get_array(), [0, 0.15, 0.3, 0.45, 0.6, 0.75])
    assert fig.axes[1].get_ylabel() == "time (s)"  # the colour bar
    dashed = [p.center for p in ax.patches if isinstance(p, Circle) and p.get_linestyle() == "--"]
    assert sorted(dashed) == [(20, 20), (40, 10)]  # where both objects started
    filled = [p.center for p in ax.patches if isinstance(p, Circle) and p.get_fill()
              and p.get_linestyle() != "--" and p.radius < 2]
    assert (30, 25) in filled and (40, 10) in filled  # where they ended
    assert "position" not in ax.get_title() and "ticks 0-18" in ax.get_title()
    assert min(t.get_fontsize() for t in ax.get_legend().get_texts()) >= 8
    plt.close(fig)


def test_bumps_count_a_push_against_one_contact_once() -> None:
    assert bumps(["forward"] * 4, [True, True, False, True]) == [0, 3]
    assert bumps(["forward", "raise_arm", "forward"], [True, False, True]) == [0]


def test_a_recorded_runs_plot_marks_as_many_collisions_as_the_simulator_counted(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import robota_teach as rt
    from robota_teach.sim.khepera import plot as plot_module

    with rt.open(tmp_path / "f.db") as db:
        k = db.sessions.new("k", robot="khepera", seed=2)
        k.learn_start("behaviour", "Ram", k=1)
        k.mould("forward", times=2)
        k.learn_stop()
        run = k.run(seed=5, steps=120)
        counted = run.result["collisions"]
        figures = []
        real = plot_module.draw_run
        monkeypatch.setattr(plot_module, "draw_run",
                            lambda *a, **kw: figures.append(real(*a, **kw)) or figures[-1])
        run.plot(tmp_path / "again.png")
    ax = figures[0].axes[0]
    assert counted >= 1
    assert f"collision ({counted})" in legend_labels(ax)
    assert ax.get_title().startswith("k.run1: Ram, ticks 0-")


def test_the_network_plot_groups_units_by_modality_and_shows_delays() -> None:
    names = ["key:2", "ir:chest_left", "motor:arm_left", "key:1", "switch:mouth"]
    cf = np.zeros((5, 5))
    cf[1, 0], cf[1, 2] = 2.0, 5.0
    delay = np.zeros((5, 5))
    delay[1, 0], delay[1, 2] = 0.55, 0.05
    fig = draw_network(names, cf, delay, "DRAMA network of d1 at tick 340 (17.0 s)")
    panels = {ax.get_title(): ax for ax in fig.axes if ax.get_title()}
    assert set(panels) == {"confidence factor cf", "delay from tp (s)"}
    cf_ax, delay_ax = panels["confidence factor cf"], panels["delay from tp (s)"]
    order = [t.get_text() for t in cf_ax.get_yticklabels()]
    assert order == ["ir:chest_left", "switch:mouth", "key:1", "key:2", "motor:arm_left"]
    for ax in (cf_ax, delay_ax):
        separators = [line for line in ax.get_lines() if line.get_gid() == "modality-separator"]
        assert len(separators) == 2 * 3  # 4 groups: 3 horizontal and 3 vertical lines
        assert min(t.get_fontsize() for t in ax.get_yticklabels()) >= 8
    shown = delay_ax.get_images()[0].get_array()
    assert shown[0, 3] == pytest.approx(0.55)  # ir:chest_left -> key:2, in the new order
    assert np.ma.is_masked(shown[0, 0])  # no self-connection drawn
    assert fig.texts[0].get_text().endswith("at tick 340 (17.0 s)")
    plt.close(fig)


def test_a_timeline_shows_durations_and_the_words_of_a_sentence() -> None:
    log = [SensorChanged("switch:hand_left", 1, 0), SensorChanged("switch:hand_left", 0, 1),
           ActuatorChanged("motor:arm_left", 1, 2), ActuatorChanged("motor:arm_left", 0, 22),
           SoundPlayed(3, "ball", 30), SoundPlayed(5, "give", 70)]
    bars = bars_of(log)
    assert Bar("motor:arm_left", 2, 20) in bars
    assert Bar("key:3", 30, 40, "ball") in bars and Bar("key:5", 70, 40, "give") in bars
    fig = draw_timeline([("retrieval by touch:hand_left (0 = trigger)", bars)], "d1.run1")
    ax = fig.axes[0]
    widths = sorted(round(float(np.ptp(path.vertices[:, 0])), 3)
                    for coll in ax.collections for path in coll.get_paths())
    assert widths == [0.05, 1.0, 2.0, 2.0]  # 1 tick, 20 ticks, two 2-second slots
    assert [t.get_text() for t in ax.texts] == ["\u201cball\u201d", "\u201cgive\u201d"]
    assert [t.get_text() for t in ax.get_yticklabels()] == \
        ["switch:hand_left", "key:3", "key:5", "motor:arm_left"]
    assert sum(line.get_gid() == "modality-separator" for line in ax.get_lines()) == 2
    plt.close(fig)


def test_drama_show_titles_the_figure_by_session_and_tick(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from robota_teach.sim.robota import plots
    from tests.cli_helpers import cli
    from tests.png_checks import assert_png_drawing

    titles = []
    real = plots.draw_network
    monkeypatch.setattr(plots, "draw_network",
                        lambda *a: titles.append(a[3]) or real(*a))

    db = tmp_path / "d.db"
    for args in (("session", "new", "d1", "--robot", "robota"), ("show", "d1", "hand-left"),
                 ("wait", "d1", "10"), ("press", "d1", "2")):
        assert cli(db, *args).exit_code == 0
    result = cli(db, "drama", "show", "d1", "--plot", str(tmp_path / "n.png"), "--json")
    assert result.exit_code == 0, result.stderr
    assert_png_drawing(tmp_path / "n.png")
    assert json.loads(result.stdout)["plot"] == str(tmp_path / "n.png")
    assert titles == ["DRAMA network of d1 at tick 11 (0.6 s)"]


def test_a_hierarchy_diagram_has_a_row_per_level_and_an_arrow_per_use() -> None:
    from robota_teach.sim.khepera.plot import draw_hierarchy

    fig = draw_hierarchy({"Top": "behaviour", "Avoid": "task", "Grab": "sequence"},
                         {"Top": ("Avoid", "Grab", "forward"), "Avoid": ("turn_left",),
                          "Grab": ("close_gripper", "raise_arm")}, "k: hierarchy")
    ax = fig.axes[0]
    nodes = {t.get_text(): t.get_gid() for t in ax.texts if (t.get_gid() or "").startswith("node")}
    assert nodes == {"Top": "node:behaviour", "Avoid": "node:task", "Grab": "node:sequence",
                     "forward": "node:primitive", "turn_left": "node:primitive",
                     "close_gripper": "node:primitive", "raise_arm": "node:primitive"}
    assert sum(t.get_gid() == "uses" for t in ax.texts) == 6
    rows = {t.get_text(): t.get_position()[1] for t in ax.texts if t.get_gid() and
            t.get_gid().startswith("node")}
    assert rows["Top"] > rows["Avoid"] > rows["Grab"] > rows["forward"]
    plt.close(fig)


def test_keys_are_in_number_order() -> None:
    bars = [Bar("key:10", 0, 1), Bar("key:3", 1, 1), Bar("motor:arm_left", 2, 1),
            Bar("ir:chest_left", 3, 1)]
    fig = draw_timeline([("t", bars)])
    assert [t.get_text() for t in fig.axes[0].get_yticklabels()] == \
        ["ir:chest_left", "key:3", "key:10", "motor:arm_left"]
    plt.close(fig)
