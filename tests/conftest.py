"""Shared fixtures: a fresh store on a SQLite file, and on PostgreSQL when one is configured.

PostgreSQL tests read ``ROBOTA_TEACH_TEST_PG_URL`` (an SQLAlchemy URL of a server where the user
may create databases); each test gets a database of its own, dropped afterwards.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
from sqlalchemy import create_engine, text
from sqlalchemy.engine import make_url

from robota_teach.storage.store import EventStore

PG_ENV = "ROBOTA_TEACH_TEST_PG_URL"


@pytest.fixture
def db_path(tmp_path: Path) -> Path:
    return tmp_path / "teach.db"


@pytest.fixture
def store(db_path: Path) -> Iterator[EventStore]:
    with EventStore.open(str(db_path)) as s:
        yield s


@pytest.fixture
def live_store(db_path: Path) -> Iterator[EventStore]:
    """The store at ``db_path`` as the app opens it: memory projections attached, so the
    CLI run on the same file and this store see the same memories."""
    from robota_teach.app.database import open_store

    with open_store(str(db_path)) as s:
        yield s


@pytest.fixture
def pg_url() -> Iterator[str]:
    """The URL of a fresh, empty PostgreSQL database (skips when no server is configured)."""
    base = os.environ.get(PG_ENV)
    if not base:
        pytest.skip(f"PostgreSQL not configured: set {PG_ENV} to run the PostgreSQL tests")
    name = f"rt_test_{uuid.uuid4().hex[:12]}"
    admin = create_engine(base, isolation_level="AUTOCOMMIT")
    with admin.connect() as conn:
        conn.execute(text(f'CREATE DATABASE "{name}"'))
    try:
        yield make_url(base).set(database=name).render_as_string(hide_password=False)
    finally:
        with admin.connect() as conn:
            conn.execute(
                text("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = :n"),
                {"n": name},
            )
            conn.execute(text(f'DROP DATABASE IF EXISTS "{name}"'))
        admin.dispose()


@pytest.fixture(params=["sqlite", "postgresql"])
def any_url(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    """A fresh database URL on each backend."""
    if request.param == "sqlite":
        return str(tmp_path / "contract.db")
    return str(request.getfixturevalue("pg_url"))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):  # type: ignore[no-untyped-def]
    """In CI (``ROBOTA_TEACH_REQUIRE_BACKENDS=1``) a PostgreSQL or TiMBL skip is a failure."""
    outcome = yield
    report = outcome.get_result()
    if not (os.environ.get("ROBOTA_TEACH_REQUIRE_BACKENDS") and report.skipped):
        return
    reason = str(call.excinfo.value) if call.excinfo else str(report.longrepr)
    if "PostgreSQL" in reason or "timbl" in reason.lower():
        report.outcome = "failed"
        report.longrepr = f"required backend missing in CI: {reason}"
