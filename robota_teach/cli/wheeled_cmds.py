"""Teaching a wheeled learner by hand: ``radio`` a word, ``drive`` the teacher robot.

Each command parses its arguments, calls one function of ``robota_teach.app.wheeled`` (which
checks the session is a wheeled one and the word or command is valid) and prints what the
learner heard, sensed, did and said, and where both robots are. ``wait`` (shared with the doll)
lets time pass.
"""

from __future__ import annotations

from typing import Annotated, Any

import typer

from robota_teach.cli.context import get_store
from robota_teach.cli.framework import JsonFlag, console, print_json
from robota_teach.core.wheeled.units import MAX_WAIT, MOTORS
from robota_teach.core.wording import count, one_of

SessionArg = Annotated[str, typer.Argument(help="A wheeled teaching session.")]
TicksOption = Annotated[int, typer.Option(
    "--ticks", min=1, help=f"Ticks of 100 ms to let pass afterwards (at most {MAX_WAIT}).")]


def default_words() -> str:
    from robota_teach.core.wheeled.vocabulary import DEFAULT_WORDS

    return one_of(word for word, _, _ in DEFAULT_WORDS)


def register(app: typer.Typer) -> None:
    app.command("radio")(radio)
    app.command("drive")(drive)


def _app() -> Any:
    from robota_teach.app import wheeled

    return wheeled


def report(result: dict[str, Any], as_json: bool, what: str) -> None:
    if as_json:
        print_json(result)
        return
    console.print(f"{what}: {count(result['events'], 'event')} recorded in "
                  f"{result['session']!r}; now at tick {result['clock']}.", highlight=False)
    for word in result["heard"]:
        fault = f" ({word['fault']})" if word["fault"] else ""
        console.print(f"  tick {word['tick']:>7}  heard {word['word']!r} = {word['bits']}"
                      f" from the {word['sender']}{fault}")
    for kind in ("sensed", "acted"):
        for bit in result[kind]:
            if bit["value"]:
                console.print(f"  tick {bit['tick']:>7}  {bit['unit']}")
    for word in result["said"]:
        console.print(f"  tick {word['tick']:>7}  the learner says {word['word']!r}")
    t, s = result["teacher"], result["learner"]
    console.print(f"  teacher at ({t['x']}, {t['y']}) heading {t['heading_deg']} deg; learner "
                  f"at ({s['x']}, {s['y']}), {result['distance_cm']} cm behind")


def radio(ctx: typer.Context, session: SessionArg,
          word: Annotated[str, typer.Argument(
              help="A word of the session's vocabulary, by name or bit-string (`session new` "
                   f"gives a session these words: {default_words()}).")],
          ticks: TicksOption = 1, as_json: JsonFlag = False) -> None:
    """Say WORD over the radio: the learner hears it; an action word also drives the teacher.

    Example: robota-teach radio w1 turn-left --ticks 30
    """
    report(_app().radio(get_store(ctx), session, word, ticks), as_json, f"radio {word}")


def drive(ctx: typer.Context, session: SessionArg,
          command: Annotated[str, typer.Argument(
              help=f"{one_of(MOTORS)} (turn-left works too).")],
          ticks: TicksOption = 1, as_json: JsonFlag = False) -> None:
    """Drive the teacher robot without a word; the learner follows it.

    Example: robota-teach drive w1 move --ticks 50
    """
    report(_app().drive(get_store(ctx), session, command, ticks), as_json, f"drive {command}")


def wait(ctx: typer.Context, session: str, ticks: int, as_json: bool) -> None:
    report(_app().wait(get_store(ctx), session, ticks), as_json, f"wait {ticks}")
