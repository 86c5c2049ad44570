"""The command group answers --help and --version without importing any command module."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robota_teach.cli.lazy import commands_of
from robota_teach.cli.main import COMMANDS
from tests.cli_helpers import cli

HEAVY = ("numpy", "sqlalchemy", "rich", "matplotlib", "sklearn", "textual",
         "robota_teach.sim", "robota_teach.app", "robota_teach.storage", "robota_teach.console")


def test_the_table_names_every_command_its_module_registers_with_its_help() -> None:
    registered: dict[str, str] = {}
    for module in {entry.module for entry in COMMANDS.values()}:
        for name, command in commands_of(module).items():
            registered[name] = module
            first = " ".join((command.help or "").split("\n\n")[0].split())
            assert COMMANDS[name].help == first, f"{name}: the table's help is out of date"
    assert {name: entry.module for name, entry in COMMANDS.items()} == registered


def modules_loaded_by(*args: str) -> set[str]:
    code = ("import sys\nfrom robota_teach.cli.main import app\n"
            f"sys.argv = ['robota-teach', *{list(args)!r}]\n"
            "try:\n    app()\nexcept SystemExit:\n    pass\n"
            "print('\\n'.join(sorted(sys.modules)), file=sys.stderr)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    return set(done.stderr.split())


@pytest.mark.parametrize("args", [("--version",), ("--help",), ()])
def test_version_and_help_load_no_simulator_store_numpy_or_rich(args: tuple[str, ...]) -> None:
    loaded = modules_loaded_by(*args)
    assert "robota_teach.cli.main" in loaded
    heavy = sorted(m for m in loaded if m.split(".")[0] in HEAVY or m.startswith(HEAVY))
    assert heavy == []


def test_a_command_loads_only_its_own_module() -> None:
    loaded = modules_loaded_by("mould", "--help")
    assert "robota_teach.cli.khepera_cmds" in loaded
    assert not {"robota_teach.cli.robota_cmds", "robota_teach.cli.memory_cmds",
                "robota_teach.cli.demo_cmds", "matplotlib", "sklearn"} & loaded


def test_a_mould_loads_what_moulding_needs_and_not_the_rest(db_path) -> None:  # type: ignore[no-untyped-def]
    assert cli(db_path, "session", "new", "k", "--robot", "khepera").exit_code == 0
    loaded = modules_loaded_by("--db", str(db_path), "mould", "k", "forward", "--times", "2")
    assert {"robota_teach.app.live_khepera", "robota_teach.sim.khepera.sim"} <= loaded
    unneeded = {"pydantic", "rich", "matplotlib", "sklearn", "robota_teach.app.khepera_eval",
                "robota_teach.app.khepera_lessons", "robota_teach.sim.khepera.teachers",
                "robota_teach.sim.khepera.worldfile", "robota_teach.core.robota.events",
                "robota_teach.sim.robota.world"}
    assert sorted(unneeded & loaded) == []


def test_help_lists_every_command_and_a_typo_gets_a_suggestion(tmp_path) -> None:  # type: ignore[no-untyped-def]
    listed = cli(tmp_path / "x.db", "--help").stdout
    assert all(f"  {name} " in listed for name, entry in COMMANDS.items() if entry.listed)
    assert "  sessions " not in listed  # another name of `session`, said in its row
    wrong = cli(tmp_path / "x.db", "mouldd", "k1")
    assert wrong.exit_code == 2 and "Did you mean 'mould'?" in wrong.stderr


# ---- the fast conversion of plain parameters ----------------------------------------------

def conversions(annotation: type, info: dict, value: object) -> tuple[object, object]:
    """(typer's own result, the fast path's result); an error is given by its message."""
    from typer._coercion import build_runtime_param, resolve_type_descriptor
    from typer.models import OptionInfo

    from robota_teach.cli.quick_params import QuickParam

    descriptor = resolve_type_descriptor(annotation, OptionInfo(**info))
    results = []
    for runtime in (build_runtime_param(descriptor),
                    QuickParam(descriptor.parameter_info, annotation, descriptor)):
        try:
            results.append(runtime._coerce_value(value, param=None, ctx=None))
        except Exception as exc:  # noqa: BLE001 (compared, not hidden)
            results.append((type(exc).__name__, str(exc)))
    return results[0], results[1]


PLAIN_VALUES = ["", " ", "0", "-0", "+5", "007", "12", " 12", "12 ", "1_000", "1e3", "1.",
                ".5", "-2.25", "1.5e-3", "inf", "-inf", "nan", "NaN", "0x10", "١٢", "9" * 18,
                "9" * 25, "abc", 3, 3.5, True, -7, 0.0]


@pytest.mark.parametrize("annotation, info", [
    (str, {}), (int, {}), (int, {"min": 1}), (int, {"min": 1, "max": 50}), (float, {}),
    (float, {"min": 0.0}),
])
def test_the_fast_conversion_gives_what_typer_gives(annotation: type, info: dict) -> None:
    for value in PLAIN_VALUES:
        full, quick = conversions(annotation, info, value)
        assert repr(quick) == repr(full) and type(quick) is type(full), (annotation, info, value)


def test_the_fast_conversion_of_a_path_gives_what_typer_gives(tmp_path: Path) -> None:
    (tmp_path / "data.c45").write_text("1,a\n")
    (tmp_path / "locked").write_text("")
    (tmp_path / "locked").chmod(0)
    values = ["data.c45", str(tmp_path / "data.c45"), str(tmp_path), str(tmp_path / "locked"),
              str(tmp_path / "missing" / "x.db"), "-", "~/x", "a b", "", "a\0b", 3]
    for value in values:
        full, quick = conversions(Path, {}, value)
        assert repr(quick) == repr(full) and type(quick) is type(full), value


@settings(max_examples=300, deadline=None)
@given(text=st.text(alphabet="0123456789+-.eE_ x", max_size=12),
       kind=st.sampled_from([int, float]))
def test_the_fast_conversion_agrees_on_any_numeral(text: str, kind: type) -> None:
    full, quick = conversions(kind, {"min": 0}, text)
    assert repr(quick) == repr(full) and type(quick) is type(full)


def subcommands_in_a_fresh_process(name: str) -> list[str]:
    """What ``robota-teach NAME`` offers when it is the only command a process builds."""
    code = ("import typer\nfrom robota_teach.cli.main import app\n"
            "group = typer.main.get_command(app)\n"
            "from typer._click import Context\nctx = Context(group)\n"
            f"command = group.get_command(ctx, {name!r})\n"
            "subs = getattr(command, 'list_commands', None)\n"
            "print(' '.join(sorted(subs(ctx))) if subs else '-')\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    return done.stdout.split()


def test_every_group_offers_its_subcommands_when_built_alone() -> None:
    """A group built lazily in a fresh process (as a user's command is) has every subcommand
    that it has once every module is loaded: none is registered by another command's module."""
    import typer
    from typer._click import Context

    from robota_teach.cli.main import app

    group = typer.main.get_command(app)
    ctx = Context(group)
    for name in COMMANDS:
        group.get_command(ctx, name)  # loads every module
    groups = {name: getattr(group.get_command(ctx, name), "list_commands", None)
              for name in COMMANDS}
    for name, subs in groups.items():
        if subs is not None:
            assert subcommands_in_a_fresh_process(name) == sorted(subs(ctx)), name
