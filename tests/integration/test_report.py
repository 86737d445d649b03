"""``spar report``: the page it writes, run once as a real process, and its parts in-process."""

from __future__ import annotations

import dataclasses
import importlib
import json
import re
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest
from matplotlib.image import imread

from server.cli import main
from server.config_file import load_robot_config
from server.report import Check, Section, write_report
from server.report_linear import modes_section
from tests.integration.test_cli import SPAR

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class _Page(HTMLParser):
    """The parts of the page the tests look at: references, ids and the check rows."""

    def __init__(self) -> None:
        super().__init__()
        self.references: list[str] = []
        self.ids: set[str] = set()
        self.rows: list[dict[str, str]] = []
        self._row: dict[str, str] | None = None
        self._cells: list[str] = []
        self._text: list[str] | None = None
        self.summary = ""
        self._in_summary = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        attributes = {k: v or "" for k, v in attrs}
        self.references += [attributes[k] for k in ("src", "href") if k in attributes]
        if "id" in attributes:
            self.ids.add(attributes["id"])
        if attributes.get("id") == "summary" or self._in_summary:
            self._in_summary += 1
        if tag == "tr" and "check" in attributes.get("class", "").split():
            self._row = attributes
            self._cells = []
        elif tag == "td" and self._row is not None:
            self._text = []

    def handle_endtag(self, tag: str) -> None:
        if self._in_summary:
            self._in_summary -= 1
        if tag == "td" and self._row is not None and self._text is not None:
            self._cells.append("".join(self._text))
            self._text = None
        elif tag == "tr" and self._row is not None:
            names = ("statement", "thesis", "model", "tolerance", "verdict")
            self.rows.append(self._row | dict(zip(names, self._cells, strict=True)))
            self._row = None

    def handle_data(self, data: str) -> None:
        if self._text is not None:
            self._text.append(data)
        if self._in_summary:
            self.summary += data


@dataclasses.dataclass(frozen=True)
class _Run:
    out: Path
    done: subprocess.CompletedProcess[str]
    html: str
    page: _Page


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> _Run:
    """``spar report`` for the thesis preset, once for the module (about 20 s)."""
    out = tmp_path_factory.mktemp("report") / "site"
    done = subprocess.run(
        [SPAR, "report", "--out", str(out)], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    text = (out / "index.html").read_text(encoding="utf-8")
    page = _Page()
    page.feed(text)
    return _Run(out=out, done=done, html=text, page=page)


def _row(run: _Run, statement: str) -> dict[str, str]:
    (row,) = [r for r in run.page.rows if r["statement"].startswith(statement)]
    return row


def _matched(row: dict[str, str]) -> bool:
    return "matched" in row["class"].split()


def test_prints_one_line_naming_the_page(report: _Run) -> None:
    assert report.done.stdout == f"Spar report: {report.out / 'index.html'}\n"
    assert (report.out / "index.html").is_file()


def test_page_references_only_files_in_its_directory(report: _Run) -> None:
    assert report.page.references  # figures and the summary's links
    for reference in report.page.references:
        assert "//" not in reference, reference  # no network, no other host
        assert ":" not in reference, reference  # no scheme (http:, data:, file:)
        if reference.startswith("#"):
            assert reference[1:] in report.page.ids
        else:
            assert (report.out / reference).is_file(), reference
    assert "url(" not in report.html
    assert "<script" not in report.html
    assert "<link" not in report.html


def test_every_png_is_a_valid_png(report: _Run) -> None:
    figures = sorted(report.out.glob("*.png"))
    referenced = {r for r in report.page.references if r.endswith(".png")}
    assert {f.name for f in figures} == referenced
    assert len(figures) >= 6
    for figure in figures:
        data = figure.read_bytes()
        assert data.startswith(PNG_SIGNATURE), figure.name
        assert data[12:16] == b"IHDR"
        assert data.endswith(b"IEND\xaeB`\x82"), figure.name
        height, width, _ = imread(figure).shape
        assert width > 100
        assert height > 100


def test_summary_counts_the_check_rows(report: _Run) -> None:
    counted = re.search(r"(\d+) of (\d+) checks matched", report.page.summary)
    assert counted is not None
    matched, total = int(counted.group(1)), int(counted.group(2))
    assert total == len(report.page.rows)
    assert matched == sum(_matched(row) for row in report.page.rows)
    assert 0 < matched < total
    # every not-matched row is listed in the summary, linked to its row
    missed = [row["id"] for row in report.page.rows if not _matched(row)]
    assert [r[1:] for r in report.page.references if r.startswith("#")] == missed


def test_known_good_and_known_bad_checks(report: _Run) -> None:
    good = _row(report, "Table 9.2: mode 1 at 70 in")
    assert _matched(good)
    assert good["verdict"] == "matched"
    bad = _row(report, "Fig 6.3: proportional loop, damping ratio")
    assert not _matched(bad)
    assert bad["verdict"].startswith("not matched")
    assert "-91% (allowed ±10%)" in bad["verdict"]
    assert bad["data-test"].endswith("test_proportional_loop_damping_ratio_0_04")


def _values(parameter_set: object) -> tuple[object, ...]:
    if hasattr(parameter_set, "values"):  # pytest.param(...)
        return tuple(parameter_set.values)
    return parameter_set if isinstance(parameter_set, tuple) else (parameter_set,)


def _strict_xfail(node: str) -> bool:
    """Whether the test ``path::function`` or ``path::function[id]`` is a strict xfail (on the
    function or on that parameter set); raises if it does not exist."""
    path, _, name = node.partition("::")
    function, _, param_id = name.partition("[")
    module = importlib.import_module(path.removesuffix(".py").replace("/", "."))
    marks = list(getattr(getattr(module, function), "pytestmark", []))
    if param_id:
        wanted = param_id.removesuffix("]")
        sets = [
            p
            for m in marks
            if m.name == "parametrize"
            for p in m.args[1]
            if "-".join(str(v) for v in _values(p)) == wanted
        ]
        assert len(sets) == 1, node
        marks += list(getattr(sets[0], "marks", []))
    return any(m.name == "xfail" and m.kwargs.get("strict") for m in marks)


def test_verdicts_agree_with_the_strict_xfails_of_the_tests(report: _Run) -> None:
    """A check is not matched exactly when the test it names is a strict xfail."""
    named = [row for row in report.page.rows if row["data-test"]]
    assert len(named) == len(report.page.rows)
    for row in named:
        assert _matched(row) is not _strict_xfail(row["data-test"]), row["statement"]


def test_page_states_configuration_date_and_version(report: _Run) -> None:
    text = report.html
    assert "preset <code>thesis</code>, no config file, no field overridden" in text
    assert re.search(r"Generated \d{4}-\d\d-\d\d \d\d:\d\d UTC by Spar \d", text)


def test_a_set_option_changes_what_the_page_states(tmp_path: Path) -> None:
    """In-process, one cheap section: the override is listed with its preset value, and the
    results move with it."""
    stiff = load_robot_config(sets=["structure.drive_stiffness_n_m=60000"])
    page = write_report(stiff, tmp_path / "stiff", sections=[modes_section], progress=False)
    base = write_report(
        load_robot_config(), tmp_path / "base", sections=[modes_section], progress=False
    )
    html = page.index.read_text(encoding="utf-8")
    assert "<code>structure.drive_stiffness_n_m</code></td><td>46158.4</td><td>60000</td>" in html
    assert "1 overridden field:" in html

    def model(report_checks: list[Check]) -> str:
        (check,) = [c for c in report_checks if c.statement == "Table 9.2: mode 2 at 60 in"]
        return check.model

    assert model(page.checks) != model(base.checks)
    assert [c.matched for c in page.checks] != [c.matched for c in base.checks]


def _broken(params: object, out_dir: Path) -> Section:
    """Ch 99 a section that fails."""
    raise ValueError("no such chapter")


def test_a_failing_section_is_reported_on_the_page(tmp_path: Path) -> None:
    report = write_report(load_robot_config(), tmp_path, sections=[_broken], progress=False)
    assert report.failed == ["Ch 99 a section that fails"]
    (check,) = report.checks
    assert not check.matched
    assert check.model == "failed: ValueError: no such chapter"
    assert "no such chapter" in report.index.read_text(encoding="utf-8")


def test_a_failing_section_is_exit_code_1_with_the_page_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr("server.report.default_sections", lambda: (modes_section, _broken))
    assert main(["report", "--out", str(tmp_path)]) == 1
    captured = capsys.readouterr()
    assert captured.out == f"Spar report: {tmp_path / 'index.html'}\n"
    assert captured.err.endswith(
        "spar: report section 'Ch 99 a section that fails' failed; the page says why\n"
    )


def test_json_prints_one_summary_document(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr("server.report.default_sections", lambda: (modes_section,))
    assert main(["report", "--out", str(tmp_path), "--json"]) == 0
    out = capsys.readouterr().out
    document = json.loads(out)
    assert out.count("\n") == 1
    assert document["index"] == str(tmp_path / "index.html")
    assert document["checks"] == 18
    assert document["not_matched"] == [
        "Table 9.1 (measured): mode 1 at 60 in",
        "Table 9.1 (measured): mode 2 at 60 in",
    ]


def test_an_out_path_that_is_a_file_is_refused(tmp_path: Path) -> None:
    target = tmp_path / "index.html"
    target.write_text("not a directory")
    done = subprocess.run(
        [SPAR, "report", "--out", str(target)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr == (
        f"spar: error: --out {target}: is a file, not a directory (give a directory; it is "
        "created if missing)\n"
    )
