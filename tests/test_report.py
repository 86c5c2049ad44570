"""``robota-teach report``: a page per experiment with every section and figure, opened in a
real headless browser (Debian's chromium) to check every figure loads."""

from __future__ import annotations

import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import threading
from collections.abc import Iterator
from html.parser import HTMLParser
from pathlib import Path

import pytest

import robota_teach as rt
from tests.cli_helpers import cli, sha256

SECTIONS = ["Teaching effort", "Memory", "Evaluation", "The paper beside ours"]


class Page(HTMLParser):
    """The headings, image sources and links of a page."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.headings: list[str] = []
        self.images: list[str] = []
        self.links: list[str] = []
        self._in_h2 = False
        self.feed(text)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        found = dict(attrs)
        self._in_h2 = tag == "h2"
        if tag == "img":
            self.images.append(str(found["src"]))
        if tag == "a":
            self.links.append(str(found["href"]))

    def handle_data(self, data: str) -> None:
        if self._in_h2:
            self.headings.append(data)
            self._in_h2 = False


@pytest.fixture(scope="module")
def taught(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A lesson-taught Khepera and Robota with a run each, and a Khepera taught by hand."""
    path = tmp_path_factory.mktemp("report") / "r.db"
    with rt.open(path) as db:
        db.teach("scared-of-light", session="light").run(seed=2)
        db.teach("robota-sequences", session="seq").run("key:3")
        k = db.sessions.new("hand", robot="khepera", seed=1)
        k.learn_start("behaviour", "Go", k=1)
        k.mould("forward", times=2)
        k.learn_stop()
    return path


@pytest.fixture(scope="module")
def report(taught: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("pages") / "report"
    before = sha256(taught)
    result = cli(taught, "report", "light", "seq", "hand", "-o", str(out), "--trials", "2",
                 "--json")
    assert result.exit_code == 0, result.stderr
    assert sha256(taught) == before  # a report changes nothing in the database
    written = json.loads(result.stdout)
    assert written["index"] == str(out / "index.html")
    assert written["pages"] == [str(out / f"{s}.html") for s in ("light", "seq", "hand")]
    return out


def test_every_page_has_its_sections_and_figures(report: Path) -> None:
    index = Page((report / "index.html").read_text(encoding="utf-8"))
    assert index.links == ["light.html", "seq.html", "hand.html"]
    figures = {
        "light": ["light-hierarchy.png", "light.run1.png", "light-paper-hierarchy.png"],
        "seq": ["seq-network.png", "seq.run1.png"],
        "hand": ["hand-hierarchy.png"],
    }
    for session, images in figures.items():
        text = (report / f"{session}.html").read_text(encoding="utf-8")
        page = Page(text)
        assert page.headings == SECTIONS
        assert page.images == images
        assert all((report / image).stat().st_size > 0 for image in images)
    light = (report / "light.html").read_text(encoding="utf-8")
    assert "Saunders, Nehaniv &amp; Dautenhahn (2006)" in light and "Figure 4" in light
    assert re.search(r"\d/2 trials \(scared-of-light\)", light)
    assert re.search(r"success_interval</td><td>0\.\d{3}-[01]\.\d{3} \(95%, Wilson\)", light)
    seq = (report / "seq.html").read_text(encoding="utf-8")
    assert "Billard (1999)" in seq and "8 of 8 items retrieved" in seq
    hand = (report / "hand.html").read_text(encoding="utf-8")
    assert "follows no built-in lesson" in hand and "No recorded run to draw" in hand


def test_the_demo_reports_with_the_evaluations_and_runs_it_made(taught: Path,
                                                                tmp_path: Path) -> None:
    from robota_teach.app import khepera, robota
    from robota_teach.app.database import open_store
    from robota_teach.app.demo import EXPERIMENTS, ExperimentResult, write_report

    with open_store(str(taught), create=False) as store:
        light = khepera.evaluate(store, "light", None, 1, 4)
        run = khepera.run(store, "light", None, None, 4, 30, None)
        results = [ExperimentResult(EXPERIMENTS[0], "light", "khepera", True, {}, light, run),
                   ExperimentResult(EXPERIMENTS[4], "seq", "robota", True, {},
                                    robota.evaluate(store, "seq"), {"run": "seq.run1"})]
        written = write_report(store, results, tmp_path / "demo-report")
    page = Page(Path(written["pages"][0]).read_text(encoding="utf-8"))
    assert run["run"] == "light.run2" and "light.run2.png" in page.images
    assert "/1 trials (scared-of-light)" in Path(written["pages"][0]).read_text(encoding="utf-8")
    assert written["index"] == str(tmp_path / "demo-report" / "index.html")


def test_a_run_or_unknown_session_is_refused_with_one_error_line(taught: Path,
                                                                 tmp_path: Path) -> None:
    for name, message in (("light.run1", "is a recorded run; report on its teaching session"),
                          ("nope", "no session named 'nope'")):
        result = cli(taught, "report", name, "-o", str(tmp_path / "r"))
        assert result.exit_code == 1
        assert result.stderr.startswith("Error: ") and message in result.stderr
        assert result.stderr.count("\n") == 1
    assert not (tmp_path / "r").exists()


# ---- in a real browser ---------------------------------------------------------------------

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync")

CHECK_PAGE = """<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="page" src="{src}" width="1200" height="900"></iframe>
<script>
const frame = document.getElementById("page");
function report() {{
  const imgs = Array.from(frame.contentDocument.images);
  const settled = i => new Promise(r => {{ i.onload = r; i.onerror = r; }});
  Promise.all(imgs.map(i => i.complete ? null : settled(i)))
    .then(() => {{ document.getElementById("result").textContent = JSON.stringify(
      imgs.map(i => ({{src: i.getAttribute("src"), width: i.naturalWidth}}))); }});
}}
frame.addEventListener("load", report);
</script></body></html>
"""


def chromium() -> str:
    found = shutil.which("chromium")
    if found is None:
        if os.environ.get("ROBOTA_TEACH_REQUIRE_BACKENDS"):
            pytest.fail("chromium is not installed (apt-get install chromium)")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    return found


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:  # noqa: A002
        pass


@pytest.fixture
def served(tmp_path: Path) -> Iterator[tuple[Path, str]]:
    """A folder served over HTTP on the loopback address, and its URL."""
    handler = functools.partial(QuietHandler, directory=str(tmp_path))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield tmp_path, f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def images_loaded(browser: str, root: Path, url: str, page: str) -> list[dict]:
    """Open ``page`` (a path under ``root``) in headless chromium; every image and its
    naturalWidth once all have loaded or failed."""
    check = root / f"check-{page.replace('/', '_')}"
    check.write_text(CHECK_PAGE.format(src=page), encoding="utf-8")
    profile = root / "profile"
    out = subprocess.run([browser, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                          "--virtual-time-budget=15000", "--dump-dom", f"{url}/{check.name}"],
                         capture_output=True, text=True, timeout=120, check=False).stdout
    found = re.search(r'<pre id="result">(.*?)</pre>', out, re.S)
    assert found is not None, out[-2000:]
    assert found.group(1) != "pending", "the page did not finish loading"
    return json.loads(found.group(1).replace("&quot;", '"'))


@pytest.mark.browser
def test_every_figure_of_the_report_loads_in_a_real_browser(report: Path, served) -> None:
    browser = chromium()
    root, url = served
    shutil.copytree(report, root / "report")
    pages = sorted(p.name for p in report.glob("*.html") if p.name != "index.html")
    assert pages == ["hand.html", "light.html", "seq.html"]
    for name in pages:
        images = images_loaded(browser, root, url, f"report/{name}")
        expected = Page((report / name).read_text(encoding="utf-8")).images
        assert [i["src"] for i in images] == expected
        assert all(i["width"] > 0 for i in images), (name, images)


@pytest.mark.browser
def test_the_browser_check_sees_a_missing_figure(served) -> None:
    browser = chromium()
    root, url = served
    (root / "broken.html").write_text('<img src="nowhere.png"><img src="ok.png">',
                                      encoding="utf-8")
    import matplotlib.pyplot as plt

    plt.imsave(root / "ok.png", [[0.0, 1.0], [1.0, 0.0]])
    images = images_loaded(browser, root, url, "broken.html")
    assert [i["width"] > 0 for i in images] == [False, True]
