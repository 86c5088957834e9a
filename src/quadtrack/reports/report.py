"""The report of a results folder, as one self-contained HTML page and as Markdown.

``contents`` says what the report holds, as a list of blocks (headings, tables, figures, ...); ``html``
and ``markdown`` render the same blocks, so the two versions cannot drift apart. The HTML embeds
every figure as a base64 PNG and needs nothing beside it; the Markdown links the PNGs in the folder.
"""

import base64
import html as _html
import json
from dataclasses import dataclass
from pathlib import Path

from .._version import __version__
from ..simulation.metrics import DEFINITIONS
from .labels import described, label
from .tables import (
    CLAIM_HEADERS,
    CLAIM_NOTE,
    EXTRA_HEADERS,
    HEADERS,
    claim_rows,
    claim_verdict,
    markdown_claim_table,
    markdown_table,
    table_rows,
)


@dataclass(frozen=True)
class Heading:
    level: int
    text: str
    anchor: str = ""


@dataclass(frozen=True)
class Text:
    text: str


@dataclass(frozen=True)
class Table:
    """A scenario's results table; ``seed`` is the scenario whose published figures are shown in
    brackets ("" for none)."""

    seed: str
    results: dict


@dataclass(frozen=True)
class Claims:
    """The paper's claim: per paper scenario and baseline, the ratios baseline / proposed
    ({scenario: tables.paper_claim(...)})."""

    claims: dict


@dataclass(frozen=True)
class Picture:
    path: str  # relative to the folder
    caption: str


@dataclass(frozen=True)
class Items:
    """A definition list: term -> description; links when ``links`` (description is the target)."""

    items: dict
    links: bool = False


@dataclass(frozen=True)
class Code:
    summary: str
    text: str


def contents(title: str, command: str, scenarios: dict, settings: dict, paper_tables: bool, claims=None) -> list:
    """The blocks of a report. ``scenarios``: {scenario: {"results": {controller: metrics},
    "figures": [(name, caption, paths)], "runs": {controller: [paths]}}} with paths relative to the
    folder; ``settings``: the study's settings (simulation, each run's configuration and its design as
    flown); ``claims``: the paper's claim ({scenario: tables.paper_claim(...)}), shown first when given."""
    blocks = [
        Heading(1, title),
        Text(f"quadtrack {__version__}. Command: {command}"),
        Items(
            {s: f"#scenario-{s}" for s in scenarios} | {"Definitions": "#definitions", "Settings": "#settings"},
            links=True,
        ),
    ]
    if claims:
        blocks += [
            Heading(2, "The paper's claim", "paper-claim"),
            Text(CLAIM_NOTE),
            Claims(claims),
            Text(claim_verdict(claims)),
        ]
    for scenario, part in scenarios.items():
        blocks += _scenario(scenario, part, paper_tables)
    return blocks + _settings(settings)


def _scenario(scenario: str, part: dict, paper_tables: bool) -> list:
    """The blocks of one scenario: its controllers, table, statuses, figures and saved runs."""
    names = ", ".join(described(c) for c in part["results"])
    statuses = "; ".join(
        f"{label(c)}: {m['status_text']}" + (f" at t = {m['status_time']:.3f} s" if m["diverged"] else "")
        for c, m in part["results"].items()
    )
    blocks = [
        Heading(2, f"Scenario: {scenario}", f"scenario-{scenario}"),
        Text(f"Controllers: {names}."),
        Table(scenario if paper_tables else "", part["results"]),
        Text(f"Status: {statuses}."),
    ]
    if paper_tables:
        blocks.append(Text("Each cell: ours, the paper's published figure in brackets."))
    blocks += [Picture(_shown(paths), caption) for _, caption, paths in part["figures"]]
    return blocks + [
        Heading(3, "Saved runs"),
        Items({f"{c}.{Path(p).suffix[1:]}": str(p) for c, ps in part["runs"].items() for p in ps}, links=True),
    ]


def _settings(settings: dict) -> list:
    """The blocks of the definitions and of the settings, gains and configurations flown."""
    blocks = [
        Heading(2, "Definitions", "definitions"),
        Items(DEFINITIONS),
        Heading(2, "Settings", "settings"),
        Items({k: str(v) for k, v in settings["simulation"].items()}),
        Text(
            "dt: control period (s); duration (s); substeps: RK4 plant steps per control period; "
            "record_every: control steps per recorded sample."
        ),
        Heading(3, "Gains flown"),
        Items({key: flown(design) for key, design in settings["designs"].items()}),
    ]
    return blocks + [
        Code(
            f"configuration and design as flown of {key}",
            json.dumps({"configuration": cfg, "design": settings["designs"][key]}, indent=2, sort_keys=True),
        )
        for key, cfg in settings["configs"].items()
    ]


def flown(design: dict) -> str:
    """The gains of a controller's design as flown (``ControllerDesign`` as a dict), one line: per loop,
    each setting and table of gains (law parameters, surface coefficients, observer gain); the funnels
    are in the design's JSON."""

    def value(v) -> str:
        if isinstance(v, dict):
            return "(" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + ")"
        return f"{v:.6g}" if isinstance(v, float) else str(v)

    return "; ".join(
        f"{loop}: " + ", ".join(f"{k} {value(v)}" for k, v in design[loop].items() if not isinstance(v, (list, tuple)))
        for loop in ("outer", "inner")
    )


def _shown(paths) -> str:
    """The file of a figure the report shows: its PNG, else its SVG."""
    return str(next((p for p in paths if str(p).endswith(".png")), paths[0]))


_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{font-size:1.7em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;font-size:.85em;margin:1em 0}th,td{border:1px solid #ccc;padding:.3em .5em}
th{background:#f2f2f2}td{text-align:right;font-variant-numeric:tabular-nums}td:first-child{text-align:left}
figure{margin:1.5em 0}figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.9em;color:#444}dt{font-weight:600}dd{margin:0 0 .4em 1.5em}
pre{background:#f7f7f7;padding:.8em;overflow:auto;font-size:.8em}
"""


def html(blocks, folder) -> str:
    """The report as one HTML page; figures are read from ``folder`` and embedded."""
    esc = _html.escape
    title = next(b.text for b in blocks if isinstance(b, Heading))
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{esc(title)}</title><style>{_CSS}</style></head><body>",
    ]
    for b in blocks:
        if isinstance(b, Heading):
            anchor = f' id="{esc(b.anchor)}"' if b.anchor else ""
            out.append(f"<h{b.level}{anchor}>{esc(b.text)}</h{b.level}>")
        elif isinstance(b, Text):
            out.append(f"<p>{esc(b.text)}</p>")
        elif isinstance(b, Table):
            head = "".join(f"<th>{esc(h)}</th>" for h in ("Method",) + HEADERS + EXTRA_HEADERS)
            rows = "".join(
                "<tr>" + "".join(f"<td>{esc(c)}</td>" for c in (label, *cells)) + "</tr>"
                for label, cells in table_rows(b.seed, b.results)
            )
            out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        elif isinstance(b, Claims):
            head = "".join(f"<th>{esc(h)}</th>" for h in ("Scenario", "Baseline") + CLAIM_HEADERS)
            rows = "".join(
                "<tr>" + "".join(f"<td>{esc(c)}</td>" for c in (s, name, *cells)) + "</tr>"
                for s, name, cells in claim_rows(b.claims)
            )
            out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        elif isinstance(b, Picture):
            data = base64.b64encode((Path(folder) / b.path).read_bytes()).decode("ascii")
            mime = "image/png" if b.path.endswith(".png") else "image/svg+xml"
            out.append(
                f'<figure><img alt="{esc(b.caption)}" src="data:{mime};base64,{data}">'
                f"<figcaption>{esc(b.caption)} ({esc(b.path)})</figcaption></figure>"
            )
        elif isinstance(b, Items) and b.links:
            out.append(
                "<ul>" + "".join(f'<li><a href="{esc(v)}">{esc(k)}</a></li>' for k, v in b.items.items()) + "</ul>"
            )
        elif isinstance(b, Items):
            out.append("<dl>" + "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in b.items.items()) + "</dl>")
        elif isinstance(b, Code):
            out.append(f"<details><summary>{esc(b.summary)}</summary><pre>{esc(b.text)}</pre></details>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def markdown(blocks) -> str:
    """The report in Markdown; figures are links to the PNGs in the folder."""
    out = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append(("#" * b.level) + " " + b.text)
        elif isinstance(b, Text):
            out.append(b.text)
        elif isinstance(b, Table):
            out.append(markdown_table(b.seed, b.results))
        elif isinstance(b, Claims):
            out.append(markdown_claim_table(b.claims))
        elif isinstance(b, Picture):
            out.append(f"![{b.caption}]({b.path})\n\n*{b.caption}*")
        elif isinstance(b, Items):
            out.append("\n".join(f"- [{k}]({v})" if b.links else f"- **{k}**: {v}" for k, v in b.items.items()))
        elif isinstance(b, Code):
            out.append(f"<details><summary>{b.summary}</summary>\n\n```json\n{b.text}\n```\n\n</details>")
    return "\n\n".join(out) + "\n"
