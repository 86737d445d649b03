"""``spar report``: one self-contained HTML page that re-runs the thesis' analyses for a robot.

The page is built from :class:`Section` objects, one per chapter, each made by a function
``f(params, out_dir) -> Section`` (:func:`default_sections` lists them; they live in
``server.report_linear``, ``server.report_simulated``, ``server.report_effectiveness`` and
``server.report_serial``). A section runs its analyses through
the ``server.analyses`` documents, draws its figures with ``server.plots`` into ``out_dir`` and
puts each result in a :class:`Check` beside the thesis' value or statement, matched or not within
the stated tolerance. The thesis' numbers come from the ``sim`` modules, where the reference
tests (``tests/reference``) read them too; a statement that is a strict xfail there is "not
matched" here, with the reason. :func:`write_report` runs the sections and writes ``index.html``
(inline CSS, PNG figures beside it, nothing fetched from the network).
"""

from __future__ import annotations

import dataclasses
import datetime
import html
import importlib.metadata
import math
import re
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from server.config_file import RobotConfig
from sim.params import RobotParams
from sim.units import LBF_N

__all__ = [
    "Check",
    "Report",
    "Section",
    "SectionFunction",
    "Table",
    "at_most",
    "default_sections",
    "holds",
    "lbf_text",
    "near",
    "percent",
    "render_page",
    "save_figure",
    "write_report",
]


@dataclass(frozen=True, kw_only=True)
class Check:
    """One result beside the thesis' value or statement."""

    statement: str
    """The quantity or statement compared."""
    thesis: str
    """The thesis' value or words."""
    model: str
    """What the model gives for this robot."""
    tolerance: str
    """The tolerance the comparison used."""
    matched: bool
    miss: str | None = None
    """When not matched: by how much."""
    reason: str | None = None
    """Why the model and the thesis differ, when that is understood (shown when not matched)."""
    test: str | None = None
    """The test (pytest node id, parameters left off) that checks the same statement."""


@dataclass(frozen=True, kw_only=True)
class Table:
    """A small table of numbers beside a section's checks."""

    caption: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


@dataclass(frozen=True, kw_only=True)
class Section:
    """One chapter's analyses: its checks, figures and an optional table."""

    title: str
    thesis_ref: str
    """Where in the thesis, e.g. "ch 4, figs 4.2–4.6"."""
    checks: list[Check]
    figures: list[str] = field(default_factory=list)
    """PNG file names in the report's directory."""
    table: Table | None = None
    notes: list[str] = field(default_factory=list)
    """What was run and what was left out, for the reader."""
    runtime_s: float = 0.0
    error: str | None = None
    """Set when the section's analyses raised; its one check then says so."""


SectionFunction = Callable[[RobotParams, Path], Section]
"""Runs one chapter's analyses for ``params``, writes its figures into the directory."""


# --- building checks (for the section functions) -------------------------------------------------


def lbf_text(value_n: float) -> str:
    """A force in lbf, with N beside it."""
    return f"{value_n / LBF_N:.1f} lbf ({value_n:.1f} N)"


def percent(value: float) -> str:
    """A fraction as a percentage."""
    return f"{100.0 * value:.1f}%"


def near(
    statement: str,
    *,
    thesis_value: float,
    model_value: float,
    rel: float,
    fmt: Callable[[float], str],
    test: str | None,
    thesis_text: str | None = None,
    reason: str | None = None,
) -> Check:
    """``model_value`` within ``rel`` of ``thesis_value`` (as ``pytest.approx(rel=...)``)."""
    deviation = model_value / thesis_value - 1.0
    matched = math.isfinite(deviation) and abs(deviation) <= rel
    return Check(
        statement=statement,
        thesis=thesis_text or fmt(thesis_value),
        model=fmt(model_value),
        tolerance=f"±{100.0 * rel:g}%",
        matched=matched,
        miss=None if matched else f"{100.0 * deviation:+.0f}% (allowed ±{100.0 * rel:g}%)",
        reason=reason,
        test=test,
    )


def at_most(
    statement: str,
    *,
    thesis: str,
    model_value: float,
    limit: float,
    fmt: Callable[[float], str],
    tolerance: str,
    test: str | None,
    strict: bool = True,
    reason: str | None = None,
) -> Check:
    """``model_value`` below ``limit`` (or at it when ``strict`` is false)."""
    matched = model_value < limit if strict else model_value <= limit
    return Check(
        statement=statement,
        thesis=thesis,
        model=fmt(model_value),
        tolerance=tolerance,
        matched=matched,
        miss=None if matched else f"{fmt(model_value - limit)} over the bound {fmt(limit)}",
        reason=reason,
        test=test,
    )


def holds(
    statement: str,
    *,
    thesis: str,
    model: str,
    tolerance: str,
    ok: bool,
    miss: str,
    test: str | None,
    reason: str | None = None,
) -> Check:
    """A statement that holds or not (``miss`` is shown only when it does not)."""
    return Check(
        statement=statement,
        thesis=thesis,
        model=model,
        tolerance=tolerance,
        matched=ok,
        miss=None if ok else miss,
        reason=reason,
        test=test,
    )


def save_figure(out_dir: Path, name: str, draw: Callable[[Path], None]) -> str:
    """Draw a figure into ``out_dir/name``; return ``name`` for :attr:`Section.figures`."""
    draw(out_dir / name)
    return name


def default_sections() -> tuple[SectionFunction, ...]:
    """The report's sections, in page order. A new section is a function ``f(params, out_dir)
    -> Section`` added to this tuple."""
    from server.report_effectiveness import compliance_section, power_effectiveness_section
    from server.report_linear import loop_section, modes_section, statics_section, workspace_section
    from server.report_serial import chapter10_section, serial_modes_section
    from server.report_simulated import power_saving_section, step_section

    return (
        workspace_section,  # ch 3
        statics_section,  # ch 4
        loop_section,  # ch 6
        step_section,  # ch 7
        power_saving_section,  # ch 8
        power_effectiveness_section,  # ch 8
        compliance_section,  # ch 8
        modes_section,  # ch 9
        serial_modes_section,  # ch 9
        chapter10_section,  # ch 10
    )


# --- running and rendering ------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class Report:
    """A finished report."""

    index: Path
    sections: list[Section]
    failed: list[str]
    """Titles of sections whose analyses raised (the page shows the error)."""
    runtime_s: float

    @property
    def checks(self) -> list[Check]:
        return [c for s in self.sections for c in s.checks]


def _summary_line(function: SectionFunction) -> str:
    doc = (function.__doc__ or function.__name__).strip()
    return doc.splitlines()[0].rstrip(".")


def _run_section(function: SectionFunction, params: RobotParams, out_dir: Path) -> Section:
    start = time.perf_counter()
    try:
        section = function(params, out_dir)
    except Exception as exc:  # a broken analysis is reported on the page, not a lost report
        detail = traceback.format_exception_only(exc)[-1].strip()
        section = Section(
            title=_summary_line(function),
            thesis_ref="—",
            error=f"{function.__module__}.{function.__name__} raised: {detail}",
            checks=[
                Check(
                    statement="The section's analyses run for this robot",
                    thesis="—",
                    model=f"failed: {detail}",
                    tolerance="no exception",
                    matched=False,
                    miss="the analyses raised",
                )
            ],
        )
    return dataclasses.replace(section, runtime_s=time.perf_counter() - start)


def write_report(
    config: RobotConfig,
    out_dir: Path,
    *,
    sections: Sequence[SectionFunction] | None = None,
    progress: bool = True,
) -> Report:
    """Run ``sections`` for ``config``'s robot and write ``out_dir/index.html`` with its figures
    (``out_dir`` is created if missing). With ``progress``, a progress bar on stderr."""
    if sections is None:
        sections = default_sections()
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    done: list[Section] = []
    if progress:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
        )

        with Progress(
            BarColumn(bar_width=24),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("{task.description}"),
            console=Console(stderr=True),
        ) as bar:
            task = bar.add_task("spar report", total=len(sections))
            for function in sections:
                bar.update(task, description=_summary_line(function))
                done.append(_run_section(function, config.params, out_dir))
                bar.advance(task)
            bar.update(task, description="every section run")
    else:
        done = [_run_section(f, config.params, out_dir) for f in sections]
    failed = [s.title for s in done if s.error is not None]
    runtime = time.perf_counter() - start
    index = out_dir / "index.html"
    report = Report(index=index, sections=done, failed=failed, runtime_s=runtime)
    index.write_text(render_page(report, config), encoding="utf-8")
    return report


_CSS = """
body { font: 15px/1.45 system-ui, sans-serif; margin: 2rem auto; max-width: 80rem;
       padding: 0 1rem; color: #1b1b1b; }
h1 { font-size: 1.6rem; margin-bottom: .2rem; }
h2 { font-size: 1.25rem; margin-top: 2.5rem; border-bottom: 1px solid #ccc; }
.ref { color: #555; font-weight: normal; font-size: .95rem; }
table { border-collapse: collapse; margin: .8rem 0; width: 100%; }
th, td { border: 1px solid #d0d0d0; padding: .3rem .5rem; text-align: left;
         vertical-align: top; }
th { background: #f3f3f3; }
tr.matched td.verdict { background: #e3f4e1; }
tr.not-matched td.verdict { background: #fbe2e0; }
table.checks { table-layout: fixed; }
table.checks td { overflow-wrap: anywhere; }
table.checks th:nth-child(1) { width: 28%; }
table.checks th:nth-child(2) { width: 23%; }
table.checks th:nth-child(3) { width: 22%; }
table.checks th:nth-child(4) { width: 14%; }
table.checks td.verdict { font-weight: 600; overflow-wrap: normal; }
.why { display: block; font-weight: normal; color: #444; }
.test { color: #666; font-size: .8rem; display: block; }
.summary { padding: .6rem 1rem; background: #f6f6f6; border-left: 4px solid #888; }
.figures img { max-width: 100%; border: 1px solid #ddd; margin: .4rem 0; }
.notes { color: #444; }
caption { text-align: left; font-weight: 600; padding: .3rem 0; }
code { font-size: .9em; }
"""


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def _format_value(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _configuration(config: RobotConfig) -> str:
    from sim.presets import preset

    base = preset(config.preset_name)
    rows = []
    for key in config.overrides:
        if key == "name":
            before: Any = base.name
            after: Any = config.params.name
        else:
            section, _, name = key.partition(".")
            before = getattr(getattr(base, section), name)
            after = getattr(getattr(config.params, section), name)
        rows.append(
            f"<tr><td><code>{_e(key)}</code></td><td>{_e(_format_value(before))}</td>"
            f"<td>{_e(_format_value(after))}</td></tr>"
        )
    source = "no config file" if config.config_path is None else f"config file {config.config_path}"
    lines = [
        f"<p>Robot <b>{_e(config.params.name)}</b>: preset <code>{_e(config.preset_name)}</code>, "
        f"{_e(source)}, "
        + (
            f"{len(rows)} overridden field{'s' if len(rows) != 1 else ''}:"
            if rows
            else "no field overridden (the thesis preset as it is)."
            if config.preset_name == "thesis"
            else "no field overridden."
        )
        + "</p>"
    ]
    if rows:
        lines.append(
            '<table class="config"><tr><th>field</th><th>preset value</th><th>this run</th></tr>'
            + "".join(rows)
            + "</table>"
        )
    return "\n".join(lines)


def _check_row(check: Check, anchor: str) -> str:
    verdict = "matched" if check.matched else "not matched"
    extra = ""
    if not check.matched:
        if check.miss:
            extra += f'<span class="why">by {_e(check.miss)}</span>'
        if check.reason:
            extra += f'<span class="why">why: {_e(check.reason)}</span>'
    test = f'<span class="test">{_e(check.test)}</span>' if check.test else ""
    return (
        f'<tr class="check {"matched" if check.matched else "not-matched"}" id="{anchor}"'
        f' data-test="{_e(check.test or "")}">'
        f"<td>{_e(check.statement)}{test}</td><td>{_e(check.thesis)}</td>"
        f"<td>{_e(check.model)}</td><td>{_e(check.tolerance)}</td>"
        f'<td class="verdict">{verdict}{extra}</td></tr>'
    )


def _table(table: Table) -> str:
    head = "".join(f"<th>{_e(c)}</th>" for c in table.columns)
    body = "".join(
        "<tr>" + "".join(f"<td>{_e(v)}</td>" for v in row) + "</tr>" for row in table.rows
    )
    return (
        f'<table class="data"><caption>{_e(table.caption)}</caption><tr>{head}</tr>{body}</table>'
    )


def render_page(report: Report, config: RobotConfig) -> str:
    """The report as one HTML document (inline CSS; figures referenced by file name)."""
    try:
        version = importlib.metadata.version("spar")
    except importlib.metadata.PackageNotFoundError:
        version = "unknown"
    now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    checks = report.checks
    matched = sum(c.matched for c in checks)
    body: list[str] = []
    missed: list[str] = []
    for number, section in enumerate(report.sections, start=1):
        anchor = f"s{number}-{_slug(section.title)}"
        rows = []
        for k, check in enumerate(section.checks, start=1):
            row_id = f"{anchor}-{k}"
            rows.append(_check_row(check, row_id))
            if not check.matched:
                missed.append(
                    f'<li><a href="#{row_id}">{_e(section.title)}: {_e(check.statement)}</a>'
                    f" — {_e(check.miss or 'not matched')}</li>"
                )
        count = sum(c.matched for c in section.checks)
        parts = [
            f'<section id="{anchor}"><h2>{number}. {_e(section.title)} '
            f'<span class="ref">— {_e(section.thesis_ref)}</span></h2>',
            f"<p>{count} of {len(section.checks)} checks matched ({section.runtime_s:.1f} s).</p>",
            '<table class="checks"><tr><th>statement or quantity</th><th>thesis</th>'
            "<th>model</th><th>tolerance</th><th>verdict</th></tr>" + "".join(rows) + "</table>",
        ]
        if section.table is not None:
            parts.append(_table(section.table))
        notes = section.notes + ([section.error] if section.error else [])
        if notes:
            parts.append(
                '<ul class="notes">' + "".join(f"<li>{_e(n)}</li>" for n in notes) + "</ul>"
            )
        if section.figures:
            parts.append(
                '<div class="figures">'
                + "".join(
                    f'<img src="{_e(name)}" alt="{_e(section.title)}: {_e(name)}">'
                    for name in section.figures
                )
                + "</div>"
            )
        parts.append("</section>")
        body.append("\n".join(parts))
    summary = (
        f'<div class="summary" id="summary"><p><b>{matched} of {len(checks)} checks matched.</b>'
        f" Spar {_e(version)}, run {_e(now)} in {report.runtime_s:.0f} s.</p>"
        + (
            "<p>Not matched:</p><ul>" + "".join(missed) + "</ul>"
            if missed
            else "<p>Every check matched.</p>"
        )
        + "</div>"
    )
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>Spar report: {_e(config.params.name)}</title>
<style>{_CSS}</style>
</head>
<body>
<h1>Spar report: {_e(config.params.name)}</h1>
<p>Every analysis of the thesis <i>Design and Analysis of a Lightweight Parallel
Cable-Controlled Manipulator</i>, re-run for this robot, each result beside the thesis' value
or statement. Generated {_e(now)} by Spar {_e(version)}.</p>
{_configuration(config)}
{summary}
{"".join(body)}
</body>
</html>
"""
