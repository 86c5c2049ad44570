"""The console application: opens the session once and shows the screen of its robot."""

from __future__ import annotations

from textual.app import App
from textual.screen import Screen

from robota_teach.console.dialogs import DIALOG_CSS
from robota_teach.core.errors import ValidationError
from robota_teach.storage.store import EventStore


class TeachApp(App[None]):
    """``realtime`` runs the doll's clock and watched executions at the robots' real tick;
    tests drive time and steps explicitly instead."""

    TITLE = "robota-teach"
    CSS = DIALOG_CSS
    ENABLE_COMMAND_PALETTE = False

    def __init__(self, store: EventStore, session: str, realtime: bool = True) -> None:
        super().__init__()
        info = store.get_session(session)
        if info.kind != "teaching":
            raise ValidationError(f"session {session!r} is a recorded {info.kind}; the console "
                                  "teaches a teaching session")
        if info.robot not in ("khepera", "robota"):
            raise ValidationError(f"session {session!r} is a {info.robot} session; the console "
                                  "teaches khepera and robota sessions (teach a wheeled one "
                                  "with radio, drive and wait)")
        self.store, self.session_name, self.robot = store, session, info.robot
        self.realtime = realtime
        self.teaching = self._open()

    def _open(self) -> object:
        from robota_teach.console import teaching

        if self.robot == "khepera":
            return teaching.KheperaTeaching(self.store, self.session_name)
        return teaching.RobotaTeaching(self.store, self.session_name)

    def get_default_screen(self) -> Screen[None]:
        if self.robot == "khepera":
            from robota_teach.console.khepera_screen import KheperaScreen

            return KheperaScreen(self.teaching, self.realtime)  # type: ignore[arg-type]
        from robota_teach.console.robota_screen import RobotaScreen

        return RobotaScreen(self.teaching, self.realtime)  # type: ignore[arg-type]
