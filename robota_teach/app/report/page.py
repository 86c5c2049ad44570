"""The HTML of a report: static pages, one stylesheet inline, figures as PNG files beside them."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from html import escape
from typing import Any

STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { margin-top: 1.6em; border-bottom: 1px solid #ccc; }
.facts { color: #555; }
table { border-collapse: collapse; margin: 0.6em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #555; }
.side { display: flex; gap: 1.5em; flex-wrap: wrap; } .side > div { flex: 1 1 420px; }
"""


@dataclass
class Section:
    heading: str
    parts: list[str] = field(default_factory=list)

    def table(self, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> Section:
        self.parts.append(table(header, rows))
        return self

    def figure(self, src: str, caption: str) -> Section:
        self.parts.append(figure(src, caption))
        return self

    def text(self, words: str) -> Section:
        self.parts.append(f"<p>{escape(words)}</p>")
        return self

    def side_by_side(self, left: str, right: str) -> Section:
        self.parts.append(f'<div class="side"><div>{left}</div><div>{right}</div></div>')
        return self

    def html(self) -> str:
        return f"<section><h2>{escape(self.heading)}</h2>\n" + "\n".join(self.parts) + \
            "</section>"


def table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    head = "".join(f"<th>{escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{escape(cell(v))}</td>" for v in row) + "</tr>"
                   for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def figure(src: str, caption: str) -> str:
    return (f'<figure><img src="{escape(src)}" alt="{escape(caption)}">'
            f"<figcaption>{escape(caption)}</figcaption></figure>")


def heading(level: int, words: str) -> str:
    return f"<h{level}>{escape(words)}</h{level}>"


def cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.3g}"
    if isinstance(value, list | tuple):
        return ", ".join(cell(v) for v in value)
    return "" if value is None else str(value)


def document(title: str, facts: str, sections: Sequence[Section]) -> str:
    body = "\n".join(s.html() for s in sections)
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{escape(title)}</title><style>{STYLE}</style></head><body>"
            f'<h1>{escape(title)}</h1><p class="facts">{escape(facts)}</p>\n{body}\n'
            "</body></html>\n")


def index(entries: Sequence[tuple[str, str, str]]) -> str:
    """The index page: (file, title, one-line summary) per report."""
    items = "".join(f'<li><a href="{escape(f)}">{escape(t)}</a>: {escape(s)}</li>'
                    for f, t, s in entries)
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>robota-teach reports</title><style>{STYLE}</style></head><body>"
            f"<h1>robota-teach reports</h1><ul>{items}</ul></body></html>\n")
