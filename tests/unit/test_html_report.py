"""The HTML report of ``claspopt reproduce`` (issue 15), built from a small synthetic report
directory: every link resolves, every claim and every figure is on the page, no script."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from claspopt.reporting.html import CAPTIONS, markdown_captions, render_markdown, write_html
from claspopt.reporting.reproduce import STEPS

CLAIMS = [
    {"id": "clasp.tension_ratio", "section": "4.D", "statement": "T_B = 1.732 T_A",
     "paper_value": 1.732, "computed": {"ratio": 1.7320508}, "tolerance": 1e-3,
     "verdict": "holds", "detail": "", "checked": "shooting vs NLP", "by_construction": ""},
    {"id": "capstan.liftoff<x>", "section": "4.F", "statement": "lift-off at s < L",
     "paper_value": None, "computed": {}, "tolerance": None, "verdict": "fails",
     "detail": "off by 3 %", "checked": "", "by_construction": "saturation"},
    {"id": "rod.thickness", "section": "4.C", "statement": "R >= D/2", "paper_value": 0.5,
     "computed": {"R": 0.4}, "tolerance": 0, "verdict": "assumption violated",
     "detail": "", "checked": "", "by_construction": ""},
]


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.ids: set[str] = set()
        self.imgs: list[str] = []
        self.tags: list[str] = []
        self.text: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        self.links += [a[k] for k in ("href", "src") if k in a]
        if tag == "img":
            self.imgs.append(a["src"])
        if "id" in a:
            self.ids.add(a["id"])

    def handle_data(self, data):
        self.text.append(data)


@pytest.fixture
def report(tmp_path: Path) -> Path:
    out = tmp_path / "rep"
    out.mkdir()
    (out / "summary.md").write_text("| scene | status |\n|---|---|\n| clasp_schematic | "
                                    "success |\n| capstan_example | not_converged |\n")
    (out / "summary.json").write_text("[]")
    (out / "claims.json").write_text(json.dumps(CLAIMS))
    (out / "claims.md").write_text("# claims\n")
    (out / "bench.md").write_text("# Bench\n\n## clasp\n\n![a curve](extra_plot.png)\n\n"
                                  "| method | error | time |\n|---|---|---|"
                                  "\n| `shooting` | 1e-12 | 3 ms |\n\n"
                                  "![accuracy versus time](fig_accuracy_vs_time.png)\n")
    for name in ("fig_clasp_3d.png", "fig_accuracy_vs_time.png", "extra_plot.png"):
        (out / name).write_bytes(b"\x89PNG\r\n\x1a\n")
    (out / "rod_contact_ranges.txt").write_text("ranges\n")
    (out / "atlas").mkdir()
    return out


def _parse(out: Path) -> tuple[_Links, str]:
    page = (out / "index.html").read_text(encoding="utf-8")
    parser = _Links()
    parser.feed(page)
    return parser, page


def test_every_link_resolves_and_nothing_runs(report):
    assert write_html(report) == report / "index.html"
    parsed, page = _parse(report)
    assert parsed.links
    for link in parsed.links:
        if link.startswith("#"):
            assert link[1:] in parsed.ids, link
        else:
            assert "://" not in link and (report / link).is_file(), link
    assert "script" not in parsed.tags and "<script" not in page.lower()


def test_every_claim_and_figure_is_on_the_page(report):
    write_html(report)
    parsed, page = _parse(report)
    text = "".join(parsed.text)
    for claim in CLAIMS:
        assert f"claim-{claim['id']}" in parsed.ids
        assert claim["id"] in text and claim["verdict"] in text
    assert "<x>" not in page  # claim text is escaped, not markup
    pngs = sorted(p.name for p in report.glob("*.png"))
    assert sorted(parsed.imgs) == pngs  # each figure once (bench.md's image links to it)
    assert CAPTIONS["fig_clasp_3d.png"] in text and "clasp: a curve" in text
    assert "1 holds, 1 fails, 1 assumption violated" in text
    for name in ("summary.md", "bench.md", "rod_contact_ranges.txt", "summary.json"):
        assert f'href="{name}"' in page
    assert "not_converged" in text and "3 ms" in text


def test_a_missing_part_is_named(tmp_path):
    write_html(tmp_path)
    text = "".join(_parse(tmp_path)[0].text)
    for name in ("summary.md", "claims.json", "bench.md", "*.png"):
        assert f"{name} was not written by this run" in text


def test_markdown_tables_and_inline():
    got = render_markdown("# T\n\n| a | b |\n|---|---|\n| `x` | **y** |\n\n- one\n- two\n")
    assert "<h3>T</h3>" in got and "<th>a</th>" in got and "<td><code>x</code></td>" in got
    assert "<strong>y</strong>" in got and got.count("<li>") == 2 and got.count("<ul>") == 1
    assert "---" not in got


def test_reproduce_writes_the_page_last():
    assert STEPS[-1][0] == "html report"


def test_emphasis_spares_snake_case_and_captions_name_the_section():
    got = render_markdown("_took 3 s_ for tension_A_apex and *extrap.* here")
    assert "<em>took 3 s</em>" in got and "tension_A_apex" in got and "<em>extrap.</em>" in got
    caps = markdown_captions("## `ocp`: error\n#### sub\n![error vs time](d/x.png)\n![y](y.png)")
    assert caps == {"x.png": "ocp: error: error vs time", "y.png": "ocp: error: y"}
