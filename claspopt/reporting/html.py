"""``index.html``: the report of ``claspopt reproduce`` as one static page.

The page is built from what the other steps wrote into the output directory: the summary table
(``summary.md``), the claims with their verdicts (``claims.json``), the bench summary
(``bench.md``), every figure (``*.png``) with a caption and the timing table of the run
(``timings.md``), plus links to the data files. It
needs no JavaScript and no network (inline CSS; images and files by relative links), so the
output directory can be copied or archived as it is. A part another step did not write is
named as missing on the page rather than left out silently.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path
from typing import Any

__all__ = ["write_html", "render_markdown", "markdown_captions", "claims_table", "CAPTIONS"]

#: the captions of the figures ``claspopt reproduce`` draws; another PNG gets its file name
CAPTIONS = {
    "fig_clasp_3d.png": "The ideal clasp in 3D: both tubes (surfaces), centrelines and the "
                        "contact line, for (60°, 120°) and the paper's (46.5°, 27°).",
    "fig_contact_diamonds.png": "Contact sets of the ideal clasp in the (s_A, s_B) plane for "
                                "families of opening-angle pairs, with the tip gap.",
    "fig_capstan_example.png": "The frictional capstan of SI Sec. 4.F (46.5°, 27°, mu = 0.32, "
                               "alpha = 1/2): kappa and beta along the tube, maximal tension "
                               "growth with saturation, and the line pressure with the lift-off "
                               "delta, by shooting and by the OCP.",
    "fig_atlas.png": "Atlas over (theta_A, theta_B) in [5°, 175°]²: contact half-lengths and "
                     "tip gap of the ideal clasp and the maximal capstan tension ratio "
                     "(mu = 0.32, alpha = 1/2).",
    "rod_opening_angle_curves.png": "Opening angle versus load for the rods of Fig. 2 "
                                    "(configurations 1-4), with the contact type along each "
                                    "curve and the arc BVP where it is not admissible.",
    "rod_boundary_layers.png": "Touch-down boundary-layer length against |n|: the elastica "
                               "length sqrt(Bbar/|n|), the separatrix prediction and the "
                               "paper's FEM fit.",
    "fig_accuracy_vs_time.png": "Benchmarks: accuracy against wall time of each method and "
                                "its baseline.",
}

#: the verdict classes of the claims table (colour only; the verdict is always written out)
VERDICT_CLASS = {"holds": "holds", "fails": "fails", "assumption violated": "assumption",
                 "not checkable": "unchecked"}

STYLE = """
body { font: 15px/1.45 system-ui, sans-serif; margin: 2em auto; max-width: 1300px;
       padding: 0 1em; color: #222; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ccc; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 3px 6px; vertical-align: top; text-align: left; }
th { background: #f0f0f0; } tr:nth-child(even) td { background: #fafafa; }
div.wide { overflow-x: auto; } table.claims td.statement { min-width: 14em; }
table.claims td.detail { min-width: 18em; }
td.holds { background: #d9f2d9 !important; } td.fails { background: #f7d4d4 !important; }
td.assumption { background: #fbeccb !important; } td.unchecked { background: #e4e4e4 !important; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 14px; color: #444; margin-top: 0.3em; }
code { background: #f3f3f3; padding: 0 2px; } nav a { margin-right: 1em; }
.missing { color: #a00; font-style: italic; }
"""


def _inline(text: str) -> str:
    """Escape ``text`` and render the inline Markdown the reports use: ``code``, **bold**,
    images (a link to the figure below: every figure is shown once, in the figures section)
    and links."""
    out = html.escape(text, quote=False)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)
    # emphasis: _x_ / *x* not inside a word (snake_case names keep their underscores)
    out = re.sub(r"(?<![\w*])\*([^*\s][^*]*?)\*(?![\w*])", r"<em>\1</em>", out)
    out = re.sub(r"(?<![\w/])_([^_\s].*?)_(?![\w/])", r"<em>\1</em>", out)
    out = re.sub(r"!\[([^\]]*)\]\(([^)\s]+)\)",
                 lambda m: f'<a href="#{_anchor(m.group(2))}">{m.group(1)} (figure below)</a>',
                 out)
    return re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', out)


def _anchor(name: str) -> str:
    return "fig-" + re.sub(r"[^A-Za-z0-9_-]", "-", Path(name).stem)


def _table(rows: list[str]) -> str:
    cells = [[c.strip() for c in r.strip().strip("|").split("|")] for r in rows]
    body = [r for r in cells[1:] if not all(set(c) <= set("-: ") for c in r)]
    head = "".join(f"<th>{_inline(c)}</th>" for c in cells[0])
    lines = ["<table>", f"<tr>{head}</tr>"]
    lines += ["<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in body]
    return "\n".join(lines + ["</table>"])


def render_markdown(text: str) -> str:
    """The Markdown subset of the report files (headings, pipe tables, lists, paragraphs,
    inline code, bold, links) as HTML; anything else shows as escaped text."""
    blocks: list[str] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith("|"):
            j = i
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                j += 1
            blocks.append(_table(lines[i:j]))
            i = j
            continue
        if m := re.match(r"(#{1,6})\s+(.*)", line):
            level = min(len(m.group(1)) + 2, 6)  # the page's own h1/h2 stay above
            blocks.append(f"<h{level}>{_inline(m.group(2))}</h{level}>")
        elif item := re.match(r"\s*[-*]\s+(.*)", line):
            blocks.append(f"<ul><li>{_inline(item.group(1))}</li></ul>")
        elif line.strip():
            blocks.append(f"<p>{_inline(line)}</p>")
        i += 1
    return "\n".join(blocks).replace("</ul>\n<ul>", "\n")


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, dict):
        return "; ".join(f"{k}: {_cell(v)}" for k, v in value.items())
    if isinstance(value, list | tuple):
        return ", ".join(_cell(v) for v in value)
    return "" if value is None else str(value)


def claims_table(claims: list[dict[str, Any]]) -> str:
    """The claims of ``claims.json`` as an HTML table, one row per claim (anchored by id)."""
    cols = ("id", "section", "statement", "paper_value", "computed", "tolerance", "verdict",
            "detail", "checked", "by_construction")
    heads = ("id", "section", "claim", "paper", "computed", "tolerance", "verdict", "detail",
             "checked independently", "by construction")
    lines = ['<table class="claims">',
             "<tr>" + "".join(f"<th>{h}</th>" for h in heads) + "</tr>"]
    for c in claims:
        cells = []
        for col in cols:
            text = html.escape(_cell(c.get(col)), quote=False)
            cls = VERDICT_CLASS.get(c.get("verdict", ""), "") if col == "verdict" else col
            cells.append(f'<td class="{cls}">{text}</td>')
        lines.append(f'<tr id="claim-{html.escape(str(c.get("id")))}">' + "".join(cells)
                     + "</tr>")
    return "\n".join(['<div class="wide">', *lines, "</table>", "</div>"])


def _verdict_counts(claims: list[dict[str, Any]]) -> str:
    counts: dict[str, int] = {}
    for c in claims:
        counts[c.get("verdict", "?")] = counts.get(c.get("verdict", "?"), 0) + 1
    return ", ".join(f"{n} {v}" for v, n in counts.items())


def _missing(name: str) -> str:
    return f'<p class="missing">{html.escape(name)} was not written by this run.</p>'


def _section_markdown(out: Path, name: str) -> str:
    path = out / name
    if not path.is_file():
        return _missing(name)
    return (f'<p>From <a href="{name}">{name}</a>.</p>\n'
            + render_markdown(path.read_text(encoding="utf-8")))


def _section_claims(out: Path) -> str:
    path = out / "claims.json"
    if not path.is_file():
        return _missing("claims.json")
    claims = json.loads(path.read_text(encoding="utf-8"))
    return (f'<p>{len(claims)} claims: {html.escape(_verdict_counts(claims))}. From '
            f'<a href="claims.json">claims.json</a> (also <a href="claims.md">claims.md</a>).'
            f"</p>\n" + claims_table(claims))


def markdown_captions(text: str) -> dict[str, str]:
    """Captions of the images a Markdown report shows (``![alt](file.png)``): the section
    (the latest heading of level 1 or 2; a deeper one names a sub-table) and the alt text,
    e.g. ``Clasp NLP: profiles against shooting: profiles``."""
    captions, heading = {}, ""
    for line in text.splitlines():
        if m := re.match(r"#{1,2}\s+(.*)", line):
            heading = m.group(1).replace("`", "")
        for alt, name in re.findall(r"!\[([^\]]*)\]\(([^)\s]+)\)", line):
            captions[Path(name).name] = f"{heading}: {alt}" if heading else alt
    return captions


def _section_figures(out: Path, extra: dict[str, str] | None = None) -> str:
    bench = out / "bench.md"
    captions = {**(markdown_captions(bench.read_text(encoding="utf-8"))
                   if bench.is_file() else {}), **(extra or {}), **CAPTIONS}
    order = list(CAPTIONS)  # the paper's figures first, in the order of the steps
    figs = []
    for png in sorted(out.glob("*.png"), key=lambda p: (
            order.index(p.name) if p.name in order else len(order), p.name)):
        caption = captions.get(png.name, png.stem.replace("_", " "))
        figs.append(f'<figure id="{_anchor(png.name)}"><img src="{png.name}" '
                    f'alt="{html.escape(caption)}">\n<figcaption><a href="{png.name}">'
                    f"{png.name}</a>: {html.escape(caption)}</figcaption></figure>")
    return "\n".join(figs) if figs else _missing("*.png")


def _section_files(out: Path) -> str:
    files = sorted(p for p in out.iterdir() if p.is_file() and p.suffix != ".png"
                   and p.name != "index.html")
    items = [f'<li><a href="{p.name}">{p.name}</a> ({p.stat().st_size:,} bytes)</li>'
             for p in files]
    return "<ul>\n" + "\n".join(items) + "\n</ul>"


def write_html(out: Path, title: str = "claspopt reproduce",
               captions: dict[str, str] | None = None) -> Path:
    """Write ``out/index.html`` from the report files in ``out``; returns its path.
    ``captions``: more figure captions (e.g. the models' studies'), by PNG file name."""
    from .. import __version__

    sections = [("summary", "Bundled scenes", _section_markdown(out, "summary.md")),
                ("claims", "The paper's claims", _section_claims(out)),
                ("bench", "Benchmarks", _section_markdown(out, "bench.md")),
                ("figures", "Figures", _section_figures(out, captions)),
                ("timings", "Timings", _section_markdown(out, "timings.md")),
                ("files", "Files", _section_files(out))]
    nav = " ".join(f'<a href="#{key}">{head}</a>' for key, head, _ in sections)
    body = "\n".join(f'<h2 id="{key}">{head}</h2>\n{text}' for key, head, text in sections)
    page = (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f"<title>{html.escape(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
            f"<h1>{html.escape(title)}</h1>\n<p>claspopt {__version__}: the main job's report "
            f"(<code>claspopt reproduce</code>).</p>\n<nav>{nav}</nav>\n{body}\n</body>\n"
            f"</html>\n")
    path = out / "index.html"
    path.write_text(page, encoding="utf-8")
    return path
