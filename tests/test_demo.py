"""The demo's bookkeeping: a first run teaches, a second reuses; both leave a sound database."""

from __future__ import annotations

from pathlib import Path

from robota_teach.app.database import open_store
from robota_teach.app.demo import Experiment, run_demo
from robota_teach.app.integrity import check_database

SMALL = (
    Experiment("robota-sequences", "Robota: eight action sequences", "complete success"),
    Experiment("scared-of-light", "Khepera: Scared of Light", "executed successfully",
               trials=3, seed=5),
)


def test_a_second_demo_run_reuses_the_sessions_and_passes_check(tmp_path: Path) -> None:
    with open_store(str(tmp_path / "demo.db")) as store:
        first = run_demo(store, experiments=SMALL)
        events = store.head_position()
        second = run_demo(store, experiments=SMALL)
        assert [r.reused for r in first] == [False, False]
        assert [r.reused for r in second] == [True, True]
        assert [r.effort for r in first] == [r.effort for r in second]
        assert [r.evaluation for r in first] == [r.evaluation for r in second]
        taught = {r.session for r in first}
        assert all(len(store.read_stream(s)) > 1 for s in taught)
        assert store.head_position() > events, "the second run records its runs"
        for name in taught:  # teaching sessions unchanged by the second run
            assert store.get_session(name).kind == "teaching"
        assert check_database(store).ok
    assert first[0].evaluation["success_rate"] == 1.0
    # the Khepera lesson's effort in the paper's terms (the lesson's own teaching seed)
    assert first[1].effort == {"competences": 5, "episodes": 92,
                               "max_scaffolds_per_competence": 2,
                               "max_episodes_per_scaffold": 40, "moulds": 983}
