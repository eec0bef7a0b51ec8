"""Self-contained HTML reports of `flapdyn analyze`, `flapdyn simulate` and `flapdyn sweep`
(``--html FILE.html``): one file to hand a collaborator, readable on a phone and in print.

Compute first, render second: the pages take results that are already computed (an
:class:`~flapdyn.studies.report.Analysis`, a simulation Dataset and its summary, a sweep summary)
and lay out the same formatted strings as the terminal reports (interfaces.text_report, the
simulate and sweep commands), so the page and the terminal show the same numbers. Figures come
from interfaces.plots and interfaces.study_plots and are embedded as SVG data URIs; the style
sheet is inline; the page needs no JavaScript and loads nothing over the network. Every value
is escaped with :func:`html.escape`.
"""

from __future__ import annotations

import base64
import html
import io
import os
import platform
import shlex
from datetime import datetime, timezone

import flapdyn

CSS = """
:root { color-scheme: light; --ink: #1b1f24; --muted: #57606a; --line: #d0d7de; --soft: #f6f8fa;
        --good: #1a7f37; --good-bg: #dafbe1; --bad: #b3261e; --bad-bg: #ffebe9; --odd: #9a6700; --odd-bg: #fff8c5; }
* { box-sizing: border-box; }
html { -webkit-text-size-adjust: 100%; text-size-adjust: 100%; }
body { margin: 0; color: var(--ink); background: #fff; line-height: 1.5; overflow-wrap: break-word;
       font: 16px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
main { max-width: 64rem; margin: 0 auto; padding: 1rem 1rem 3rem; }
h1 { font-size: 1.55rem; line-height: 1.25; margin: 0.5rem 0 0.25rem; }
h2 { font-size: 1.2rem; margin: 2rem 0 0.5rem; padding-bottom: 0.2rem; border-bottom: 1px solid var(--line); }
h3 { font-size: 1rem; margin: 1.2rem 0 0.4rem; }
p { margin: 0.35rem 0; }
.subtitle { color: var(--muted); margin: 0 0 0.8rem; }
.verdict { border-left: 0.4rem solid var(--odd); background: var(--odd-bg); padding: 0.7rem 0.9rem; margin: 1rem 0;
           border-radius: 0.3rem; }
.verdict.stable { border-color: var(--good); background: var(--good-bg); }
.verdict.unstable { border-color: var(--bad); background: var(--bad-bg); }
.verdict .label { font-weight: 700; letter-spacing: 0.02em; }
.made { font-size: 0.85rem; color: var(--muted); background: var(--soft); border: 1px solid var(--line);
        border-radius: 0.3rem; padding: 0.5rem 0.75rem; }
.made dl { display: grid; grid-template-columns: max-content 1fr; gap: 0.1rem 0.8rem; margin: 0; }
.made dt { font-weight: 600; }
.made dd { margin: 0; min-width: 0; }
code, .mono { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas, "Liberation Mono", monospace;
              font-size: 0.86em; }
code.cmd, code.path { white-space: pre-wrap; word-break: break-all; }
nav.toc { font-size: 0.9rem; margin: 0.8rem 0; }
nav.toc ol { display: flex; flex-wrap: wrap; gap: 0.2rem 1rem; list-style: none; padding: 0; margin: 0; }
nav.toc a { color: #0550ae; text-decoration: none; }
.scroll { overflow-x: auto; max-width: 100%; margin: 0.5rem 0; -webkit-overflow-scrolling: touch; }
table { border-collapse: collapse; font-size: 0.9rem; }
caption { text-align: left; color: var(--muted); font-size: 0.85rem; padding-bottom: 0.25rem; }
th, td { padding: 0.3rem 0.6rem; border-bottom: 1px solid var(--line); vertical-align: top; text-align: left;
         overflow-wrap: normal; }
table.methods td:nth-child(1) { min-width: 10rem; } table.methods td:nth-child(2) { min-width: 12rem; }
table.methods td:nth-child(3) { min-width: 12rem; }
table.refs td:nth-child(2) { min-width: 16rem; } table.refs td:nth-child(3) { min-width: 12rem; }
table.cited td:nth-child(3) { min-width: 16rem; }
table.refs td:nth-child(1), table.cited td:nth-child(-n+2), table.modes td { white-space: nowrap; }
thead th { background: var(--soft); border-bottom: 2px solid var(--line); white-space: nowrap; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.nowrap { white-space: nowrap; }
table.kv th { white-space: nowrap; font-weight: 600; }
tr.trusted td { font-weight: 600; }
td.yes { color: var(--good); } td.no { color: var(--bad); font-weight: 600; }
.lines p.indent { margin-left: 1.2rem; color: #333; }
.note { color: var(--muted); font-size: 0.9rem; }
ul.warnings { padding-left: 1.2rem; } ul.warnings li { margin: 0.25rem 0; }
.figures { display: grid; grid-template-columns: repeat(auto-fit, minmax(min(100%, 22rem), 1fr)); gap: 1rem;
           align-items: start; }
.figures.small { grid-template-columns: repeat(auto-fit, minmax(min(100%, 10rem), 1fr)); }
figure { margin: 0.75rem 0; }
figure img { display: block; max-width: 100%; height: auto; margin: 0 auto; }
figcaption { font-size: 0.85rem; color: var(--muted); margin-top: 0.3rem; }
.wide figure img { min-width: 40rem; }
.wide figcaption { position: sticky; left: 0; max-width: calc(100vw - 2rem); }
footer { margin-top: 2.5rem; font-size: 0.85rem; color: var(--muted); }
@media (max-width: 40rem) {
  body { font-size: 15px; }
  main { padding: 0.6rem 0.75rem 2rem; }
  h1 { font-size: 1.3rem; }
  th, td { padding: 0.25rem 0.45rem; }
  .made dl { grid-template-columns: 1fr; }
  .made dd { margin-bottom: 0.25rem; }
}
@media print {
  @page { margin: 14mm 12mm; }
  body { font-size: 10pt; }
  main { max-width: none; padding: 0; }
  nav.toc { display: none; }
  .scroll { overflow: visible; }
  table { font-size: 8.5pt; }
  td.num, th.num, thead th { white-space: normal; }
  h2, h3 { break-after: avoid; page-break-after: avoid; }
  figure, tr, .verdict, .made { break-inside: avoid; page-break-inside: avoid; }
  .verdict, thead th, .made { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  .wide figure img { min-width: 0; }
  .wide figcaption { position: static; max-width: none; }
  figure img { max-height: 120mm; }
}
"""


# --------------------------------------------------------------------------------------------
# pieces


def esc(value) -> str:
    """``html.escape(str(value))`` (quotes escaped too).

    Parameters
    ----------
    value : object
        Anything with a ``str``.

    Returns
    -------
    str
    """
    return html.escape(str(value), quote=True)


def figure_data_uri(fig, *, fmt: str = "svg", dpi: int = 150) -> str:
    """A matplotlib figure as a ``data:`` URI (SVG, or PNG at ``dpi``), the figure then closed.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    fmt : {"svg", "png"}
        SVG keeps the figure sharp in print; PNG is smaller for figures with many points.
    dpi : int
        Dots per inch of a PNG [1/inch].

    Returns
    -------
    str
        ``data:image/svg+xml;base64,...`` or ``data:image/png;base64,...``.
    """
    from flapdyn.interfaces.plots import lazy_pyplot

    buffer = io.BytesIO()
    if fmt == "svg":
        fig.savefig(buffer, format="svg", metadata={"Date": None, "Creator": None, "Type": None, "Format": None})
        mime = "image/svg+xml"
    elif fmt == "png":
        fig.savefig(buffer, format="png", dpi=dpi, metadata={"Software": None})
        mime = "image/png"
    else:
        raise ValueError(f"fmt = {fmt!r}: allowed 'svg' or 'png'")
    lazy_pyplot().close(fig)
    return f"data:{mime};base64,{base64.b64encode(buffer.getvalue()).decode('ascii')}"


def figure_html(fig, alt: str, caption: str = "", *, fmt: str = "svg") -> str:
    """A ``<figure>`` with the figure embedded (:func:`figure_data_uri`) and its caption.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    alt : str
        Text alternative of the image.
    caption : str
        Caption below it (escaped).
    fmt : {"svg", "png"}

    Returns
    -------
    str
    """
    uri = figure_data_uri(fig, fmt=fmt)
    cap = f"<figcaption>{esc(caption)}</figcaption>" if caption else ""
    return f'<figure><img src="{uri}" alt="{esc(alt)}">{cap}</figure>'


def table_html(header, rows, *, numeric=(), caption: str = "", row_classes=None, cell_classes=None,
               table_class: str = "") -> str:
    """A table in a horizontally scrolling box (narrow screens scroll the table, not the page).

    Parameters
    ----------
    header : sequence of str
        Column headings.
    rows : sequence of sequence
        Cells (escaped).
    numeric : collection of int
        Columns to right-align with tabular figures.
    caption : str
    row_classes : sequence of str, optional
        A class per row.
    cell_classes : callable, optional
        ``(row index, column index) -> class`` (or "").
    table_class : str

    Returns
    -------
    str
    """
    head = "".join(f'<th scope="col"{_cls(["num"] if i in numeric else [])}>{esc(h)}</th>' for i, h in enumerate(header))
    body = []
    for r, row in enumerate(rows):
        cls = _cls([row_classes[r]] if row_classes else [])
        cells = []
        for c, cell in enumerate(row):
            names = (["num"] if c in numeric else []) + ([cell_classes(r, c)] if cell_classes else [])
            cells.append(f"<td{_cls(names)}>{esc(cell)}</td>")
        body.append(f"<tr{cls}>{''.join(cells)}</tr>")
    cap = f"<caption>{esc(caption)}</caption>" if caption else ""
    tcls = _cls([table_class])
    return (f'<div class="scroll"><table{tcls}>{cap}<thead><tr>{head}</tr></thead>'
            f"<tbody>{''.join(body)}</tbody></table></div>")


def _cls(names) -> str:
    names = [n for n in names if n]
    return f' class="{esc(" ".join(names))}"' if names else ""


def kv_table(rows, caption: str = "") -> str:
    """A two-column table of (label, text) rows, labels as row headings.

    Parameters
    ----------
    rows : sequence of (str, str)
    caption : str

    Returns
    -------
    str
    """
    body = "".join(f'<tr><th scope="row">{esc(k)}</th><td>{esc(v)}</td></tr>' for k, v in rows)
    cap = f"<caption>{esc(caption)}</caption>" if caption else ""
    return f'<div class="scroll"><table class="kv">{cap}<tbody>{body}</tbody></table></div>'


def lines_html(lines) -> str:
    """Report lines as paragraphs: a line indented in the terminal report continues the one
    before it and is indented here too.

    Parameters
    ----------
    lines : sequence of str

    Returns
    -------
    str
    """
    lines = [line for line in lines if line.strip()]
    base = min((len(line) - len(line.lstrip(" ")) for line in lines), default=0)
    out = []
    for line in lines:
        indent = len(line) - len(line.lstrip(" ")) > base
        out.append(f"<p{_cls(['indent'] if indent else [])}>{esc(line.strip())}</p>")
    return f'<div class="lines">{"".join(out)}</div>'


def verdict_html(stable, label: str, text: str) -> str:
    """The verdict box: green when ``stable`` is True, red when False, amber when None.

    Parameters
    ----------
    stable : bool or None
    label : str
        The bold lead ("Verdict", "Status").
    text : str

    Returns
    -------
    str
    """
    cls = {True: "stable", False: "unstable"}.get(stable, "unknown")
    return (f'<div class="verdict {cls}" role="status" id="verdict"><span class="label">{esc(label)}:</span> '
            f'{esc(text)}</div>')


def command_text(argv) -> str:
    """The command line that made a report, as a shell would take it back.

    Parameters
    ----------
    argv : sequence of str or None
        The arguments after ``flapdyn`` (None: unknown, e.g. a report made from Python).

    Returns
    -------
    str
    """
    if argv is None:
        return "(made from Python, not from the command line)"
    return shlex.join(["flapdyn", *map(str, argv)])


def made_at() -> datetime:
    """The time a report is made: now (local time zone), or ``$SOURCE_DATE_EPOCH`` [s since
    1970, UTC] when set, for reproducible documentation builds.

    Returns
    -------
    datetime.datetime
    """
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch and epoch.strip().isdigit():
        return datetime.fromtimestamp(int(epoch), tz=timezone.utc)
    return datetime.now().astimezone()


def provenance_rows(argv, when: datetime | None = None, extra=()) -> list[tuple[str, str]]:
    """(label, text) rows saying what made a report: the command, flapdyn's version, the date,
    Python and the platform.

    Parameters
    ----------
    argv : sequence of str or None
        See :func:`command_text`.
    when : datetime.datetime, optional
        Default :func:`made_at`.
    extra : sequence of (str, str)
        Rows to add (the load model, ...).

    Returns
    -------
    list of (str, str)
    """
    when = made_at() if when is None else when
    return [("command", command_text(argv)), ("flapdyn", flapdyn.__version__),
            ("date", when.isoformat(timespec="seconds")), *extra,
            ("python", f"{platform.python_version()} on {platform.system()} {platform.machine()}")]


def made_html(rows) -> str:
    """The provenance box (:func:`provenance_rows`), the command in monospace.

    Parameters
    ----------
    rows : sequence of (str, str)

    Returns
    -------
    str
    """
    items = []
    for k, v in rows:
        value = f'<code class="cmd" id="command">{esc(v)}</code>' if k == "command" else esc(v)
        items.append(f"<dt>{esc(k)}</dt><dd>{value}</dd>")
    return f'<div class="made" id="made-by"><dl>{"".join(items)}</dl></div>'


def sources_html(flyer) -> str:
    """The flyer's data sources: its data file, the citations of its ``[sources]`` table with
    the fields that cite each, and every cited field's source and note.

    Parameters
    ----------
    flyer : flapdyn.models.flyer.Flyer

    Returns
    -------
    str
    """
    src = flyer.sources or {}
    refs = dict(src.get("references", {}))
    cites = {k: v for k, v in dict(src.get("citations", {})).items() if v.get("source") or v.get("note")}
    parts = []
    if src.get("file"):
        parts.append(f'<p>Data file: <code class="path">{esc(src["file"])}</code></p>')
    if refs:
        users = {key: [f for f, c in cites.items() if c.get("source") == key] for key in refs}
        rows = [(key, text, ", ".join(users[key]) or "-") for key, text in refs.items()]
        parts.append(table_html(("key", "citation", "cited by"), rows, caption="References of the flyer file",
                                table_class="refs"))
    else:
        parts.append('<p class="note">The flyer file cites no sources.</p>')
    if cites:
        rows = [(f, c.get("source") or "-", c.get("note") or "") for f, c in cites.items()]
        parts.append(table_html(("field", "source", "note"), rows, caption="Cited values (as the flyer file gives "
                                                                          "them; a trim may change some)",
                                table_class="cited"))
    return "".join(parts)


def page(title: str, body: str, *, description: str = "") -> str:
    """A complete HTML document: viewport meta for phones, the inline style sheet, no script.

    Parameters
    ----------
    title : str
        The document title (escaped).
    body : str
        HTML of the main content (already escaped).
    description : str
        Meta description.

    Returns
    -------
    str
    """
    meta = f'<meta name="description" content="{esc(description)}">' if description else ""
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<meta name=\"generator\" content=\"flapdyn {esc(flapdyn.__version__)}\">\n{meta}\n"
            f"<title>{esc(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n{body}\n</main>\n"
            "</body>\n</html>\n")


def _section(ident: str, heading: str, content: str) -> str:
    return f'<section id="{esc(ident)}"><h2>{esc(heading)}</h2>{content}</section>'


def _toc(items) -> str:
    links = "".join(f'<li><a href="#{esc(i)}">{esc(t)}</a></li>' for i, t in items)
    return f'<nav class="toc" aria-label="Contents"><ol>{links}</ol></nav>'


def _footer(argv) -> str:
    return (f"<footer>Made by flapdyn {esc(flapdyn.__version__)} with <code>{esc(command_text(argv))}</code>. "
            "Self-contained: figures embedded, no scripts, no network access.</footer>")


def write_html(target, text: str, flag: str = "--html"):
    """Write a report atomically (interfaces.outputs.write_output: kept in a temporary folder,
    with a one-line error, when the write fails).

    Parameters
    ----------
    target : pathlib.Path
        Checked before the work with ``prepare_output(path, flag, (".html", ".htm"))``.
    text : str
        The document.
    flag : str
        The option named in errors.

    Returns
    -------
    pathlib.Path
    """
    from flapdyn.interfaces.outputs import write_output

    return write_output(target, lambda tmp: tmp.write_text(text, encoding="utf-8"), flag)


HTML_SUFFIXES = (".html", ".htm")


# --------------------------------------------------------------------------------------------
# flapdyn analyze


def analysis_verdict(an) -> tuple[bool | None, str]:
    """(stable, text) of the report's verdict: Floquet of the true periodic orbit when the
    analysis has its stability report (its ``verdict_text``), else direct averaging.

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    (bool or None, str)
    """
    from flapdyn.interfaces.text_report import direct_averaging_line

    if an.stability is not None:
        return an.stability.trusted.stable, an.stability.verdict_text()
    line = direct_averaging_line(an)
    kinds = {m.stability for m in an.averaged.modes}
    stable = None if "neutral" in kinds and "unstable" not in kinds else an.averaged.stable   # neutral: no verdict
    return stable, line.removeprefix("Direct averaging: ") + " by direct averaging (no Floquet analysis: --no-floquet)"


def _mode_shape_rows(an):
    import cmath
    import math

    rows = []
    for m in an.averaged.modes:
        lam = m.eigenvalue
        text = f"{lam.real:.4g} +/- {abs(lam.imag):.4g}i" if m.is_oscillatory else f"{lam.real:.4g}"
        cells = []
        for z in m.eigenvector:
            mag = abs(z)
            phase = round(math.degrees(cmath.phase(z))) % 360
            phase = phase - 360 if phase > 180 else phase       # (-180, 180], no "-0"
            cells.append("0" if mag < 5e-4 else f"{mag:.3f} at {phase:+d} deg" if phase else f"{mag:.3f}")
        rows.append((text, *cells, m.motion))
    return rows


def _mode_figure(mode):
    from flapdyn.interfaces.plots import lazy_pyplot, plot_mode_shape

    fig = lazy_pyplot().figure(figsize=(3.0, 3.2), layout="constrained")
    plot_mode_shape(mode, fig.add_subplot(projection="polar"))
    return fig


def analysis_html(an, *, argv=None, when: datetime | None = None) -> str:
    """The HTML report of one analysis (``flapdyn analyze --html``).

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis
        From :func:`flapdyn.studies.report.analyze`.
    argv : sequence of str, optional
        The command-line arguments after ``flapdyn`` that made it (shown with the version).
    when : datetime.datetime, optional
        The date shown (default: now, or ``$SOURCE_DATE_EPOCH``).

    Returns
    -------
    str
        A complete, self-contained HTML document.
    """
    from flapdyn.interfaces import plots
    from flapdyn.interfaces.text_report import (METHOD_COLUMNS, MODE_COLUMNS, STATE_LABELS, averaging_lines,
                                                comparison_notes, derivative_notes, derivative_rows, flyer_rows,
                                                matrix_rows, method_rows, mode_rows, routh_lines, trim_lines)

    f = an.flyer
    stable, verdict = analysis_verdict(an)
    title = f"flapdyn analyze: {f.name}"
    head = [f"<h1>{esc(title)}</h1>"]
    if f.description:
        head.append(f'<p class="subtitle">{esc(f.description)}</p>')
    head.append(verdict_html(stable, "Verdict", verdict))
    head.append(made_html(provenance_rows(argv, when, (("loads", an.model.summary()),))))
    toc = [("flyer", "Flyer"), ("sources", "Sources"), ("trim", "Trim"), ("derivatives", "Derivatives"),
           ("averaged", "Averaged system"), ("methods", "Methods"), ("modes", "Mode shapes"),
           ("warnings", "Warnings")]
    if an.stability is None:
        toc.remove(("methods", "Methods"))
    head.append(_toc(toc))
    sections = [_section("flyer", "Flyer", kv_table(flyer_rows(f, an.model))),
                _section("sources", "Data sources", sources_html(f))]
    trim = trim_lines(an.trim)
    sections.append(_section("trim", "Trim", f"<p><strong>{esc(trim[0])}</strong></p>" + lines_html(trim[1:])))
    sections.append(_section(
        "derivatives", "Cycle-averaged stability derivatives",
        table_html(("derivative", "dimensional", "unit", "nondimensional"), derivative_rows(an), numeric=(1, 3),
                   caption="Body axes x forward, z down, pitch nose-up; state [u, w, q, theta]")
        + "".join(f'<p class="note">{esc(n)}</p>' for n in derivative_notes(an))))
    matrix = [[*row, f"d{s}/dt"] for row, s in zip(matrix_rows(an), STATE_LABELS)]
    averaged = (table_html((*STATE_LABELS, ""), matrix, numeric=(0, 1, 2, 3),
                           caption="Averaged linear system d/dt [u, w, q, theta] = A [u, w, q, theta] (SI)")
                + "<h3>Eigenvalues of the averaged system</h3>"
                + table_html(MODE_COLUMNS, mode_rows(an), numeric=(1, 2, 3, 4),
                             caption="Response: the classes of seed 003 Fig. 2", table_class="modes")
                + lines_html(routh_lines(an)) + lines_html(averaging_lines(an)))
    if an.stability is None:
        averaged += plots_html([(plots.plot_rates(an).figure, "Eigenvalues of the averaged system in the complex "
                                 "plane", "Eigenvalues of direct averaging [1/s]; right of the imaginary axis is "
                                 "unstable.")])
    sections.append(_section("averaged", "Averaged system", averaged))
    if an.stability is not None:
        st = an.stability
        rows = method_rows(an)
        classes = ["trusted" if m.key == "floquet_periodic_orbit" else "" for m in st.methods]
        cells = (lambda r, c: ("yes" if rows[r][2].startswith("yes") else "no" if rows[r][2].startswith("NO")
                               else "") if c == 2 else "")
        figs = plots_html([
            (plots.plot_rates(an).figure, "Eigenvalues and Floquet exponents of every method in the complex plane",
             "Eigenvalues of the averaged systems and Floquet exponents [1/s] of every method; the trusted "
             "method (Floquet of the true periodic orbit) as stars. Right of the imaginary axis: unstable."),
            (plots.plot_multipliers(an).figure, "Floquet multipliers and the unit circle",
             "Floquet multipliers over one wingbeat with the unit circle (outside: unstable); open markers: "
             "exp(lambda T) of the averaged systems' eigenvalues.")])
        sections.append(_section(
            "methods", "Stability by method",
            table_html(METHOD_COLUMNS, rows, row_classes=classes, cell_classes=cells, table_class="methods",
                       caption="Eigenvalues of the averaged systems, Floquet exponents of the time-periodic "
                               "system; 1/s")
            + lines_html(comparison_notes(an)) + verdict_html(stable, "Verdict", verdict).replace(
                'id="verdict"', 'id="verdict-methods"') + figs))
    shapes = table_html(("eigenvalue [1/s]", "u / U_ref", "w / U_ref", "q c / U_ref", "theta [rad]", "mode"),
                        _mode_shape_rows(an), numeric=(1, 2, 3, 4),
                        caption="Eigenvectors of the averaged system in scaled states, largest component 1: "
                                "magnitude at phase", table_class="modes")
    phasors = "".join(figure_html(_mode_figure(m), f"Phasor diagram of the mode {m.motion}") for m in an.averaged.modes)
    sections.append(_section("modes", "Mode shapes", shapes + f'<div class="figures small">{phasors}</div>'
                             + '<p class="note">Phasor diagrams: each state\'s component of the eigenvector as an '
                               'arrow (length: magnitude, angle: phase), least stable mode first.</p>'))
    warns = an.warnings()
    sections.append(_section("warnings", "Warnings and notes", (
        '<ul class="warnings">' + "".join(f"<li>{esc(w)}</li>" for w in warns) + "</ul>") if warns
        else '<p class="note">None.</p>'))
    body = "\n".join(["<header>", *head, "</header>", *sections, _footer(argv)])
    return page(f"{title} - {verdict[:80]}", body, description=f"flapdyn stability report of {f.name}")


def plots_html(items, *, single: bool = False, fmt: str = "svg") -> str:
    """Figures side by side on wide screens, one above the other on narrow ones.

    Parameters
    ----------
    items : sequence of (Figure, str, str)
        (figure, alt text, caption).
    single : bool
        One figure per row regardless of the width.
    fmt : {"svg", "png"}

    Returns
    -------
    str
    """
    inner = "".join(figure_html(fig, alt, caption, fmt=fmt) for fig, alt, caption in items)
    return inner if single else f'<div class="figures">{inner}</div>'


# --------------------------------------------------------------------------------------------
# flapdyn simulate


def simulation_html(summary: dict, lines, ds, tr, *, argv=None, when: datetime | None = None,
                    cycle_rows=(), figure=None) -> str:
    """The HTML report of one disturbance simulation (``flapdyn simulate --html``).

    Parameters
    ----------
    summary : dict
        The JSON summary of the run (``flapdyn simulate --json``).
    lines : sequence of str
        The terminal report's lines (the same text).
    ds : xarray.Dataset
        The simulation (:func:`flapdyn.studies.simulation.simulate_flyer`), drawn with
        :func:`flapdyn.interfaces.plots.figure_for_simulation` unless ``figure`` is given.
    tr : flapdyn.studies.trim.TrimResult
        The trim it started from.
    argv : sequence of str, optional
        The command-line arguments after ``flapdyn``.
    when : datetime.datetime, optional
    cycle_rows : sequence of sequence of str
        The cycle-mean table of the terminal report (cycle, u [m/s], w [m/s], q [deg/s],
        theta [deg]).
    figure : matplotlib.figure.Figure, optional
        The figure to embed.

    Returns
    -------
    str
    """
    from flapdyn.interfaces.plots import figure_for_simulation
    from flapdyn.interfaces.text_report import flyer_rows, trim_lines

    flyer = tr.flyer
    status = summary["status"]
    stable = {"diverged": False, "diverging": False, "bounded": True, "converging": True}.get(status)
    title = f"flapdyn simulate: {flyer.name}"
    lines = [ln for ln in lines if ln.strip()]
    head = [f"<h1>{esc(title)}</h1>", f'<p class="subtitle">{esc(lines[0].split(": ", 1)[-1])}</p>',
            verdict_html(stable, "Status", summary["status_text"]),
            made_html(provenance_rows(argv, when, (("loads", tr.model.summary()),))),
            _toc([("run", "Run"), ("figure", "Figure"), ("cycles", "Cycle means"), ("flyer", "Flyer"),
                  ("sources", "Sources"), ("trim", "Trim")])]
    table_start = next((i for i, ln in enumerate(lines) if ln.lstrip().startswith("cycle ")), len(lines))
    outputs = [ln for ln in lines[table_start:] if ln.lstrip().startswith(("data:", "figure:", "report:"))]
    run = lines_html(lines[1:table_start] + outputs)
    fig = figure if figure is not None else figure_for_simulation(ds).figure
    sections = [
        _section("run", "Run", run),
        _section("figure", "Response", '<div class="scroll wide">' + figure_html(fig, "Time histories of theta, q and V_x and the synchronization "
                                                        "of Delta V_x with the stroke",
                                                   "The figure of flapdyn simulate --plot: the full response, its "
                                                   "cycle means and the averaged systems' responses; right: the "
                                                   "oscillatory body speed against the stroke position.")
                 + "</div>"),
        _section("cycles", "Cycle means", table_html(("cycle", "u [m/s]", "w [m/s]", "q [deg/s]", "theta [deg]"),
                                                     cycle_rows, numeric=(0, 1, 2, 3, 4),
                                                     caption="Means over wingbeats (as in the terminal report)")),
        _section("flyer", "Flyer", kv_table(flyer_rows(flyer, tr.model))),
        _section("sources", "Data sources", sources_html(flyer)),
    ]
    trim = trim_lines(tr)
    sections.append(_section("trim", "Trim", f"<p><strong>{esc(trim[0])}</strong></p>" + lines_html(trim[1:])))
    body = "\n".join(["<header>", *head, "</header>", *sections, _footer(argv)])
    return page(f"{title} - {summary['status_text'][:80]}", body,
                description=f"flapdyn disturbance simulation of {flyer.name}")


# --------------------------------------------------------------------------------------------
# flapdyn sweep


def sweep_html(summary: dict, lines, *, flyer=None, model=None, figure=None, ranges=None, argv=None,
               when: datetime | None = None, note: str | None = None) -> str:
    """The HTML summary of a parameter study (``flapdyn sweep --html``): its design, status and
    stable fractions, with the root locus of the direct-averaging eigenvalues.

    Parameters
    ----------
    summary : dict
        The JSON summary (``flapdyn sweep --json``).
    lines : sequence of str
        The terminal report's lines.
    flyer : flapdyn.models.flyer.Flyer, optional
        The base flyer of the study (its file's values; a point's trim changes some).
    model : load model, optional
        Its load model.
    figure : matplotlib.figure.Figure, optional
        The root / parameter locus (interfaces.study_plots.figure_for_sweep).
    ranges : dict, optional
        Swept parameter -> (smallest, largest) value.
    argv : sequence of str, optional
    when : datetime.datetime, optional
    note : str, optional
        Why there is no figure.

    Returns
    -------
    str
    """
    from flapdyn.interfaces.text_report import flyer_rows

    title = f"flapdyn sweep: {summary['flyer']}"
    fractions = summary.get("stable_fraction") or {}
    trusted = fractions.get("floquet_orbit", fractions.get("direct"))
    which = "Floquet of the true periodic orbit" if "floquet_orbit" in fractions else "direct averaging"
    if trusted is None or trusted != trusted:
        status_text, stable = f"{summary['ok']} of {summary['points']} points ok; no stable fraction", None
    else:
        status_text = (f"{trusted:.3f} of the {summary['ok']} ok points are stable by {which} "
                       f"({summary['done']} of {summary['points']} points done)")
        stable = True if trusted == 1 else False if trusted == 0 else None
    head = [f"<h1>{esc(title)}</h1>", f'<p class="subtitle">{esc(summary["design"])}</p>',
            verdict_html(stable, "Stable", status_text),
            made_html(provenance_rows(argv, when, (("loads", model.summary()),) if model is not None else ()))]
    sections = [_section("summary", "Study", lines_html(lines[1:]))]
    if ranges:
        sections.append(_section("design", "Swept parameters", table_html(
            ("parameter", "smallest", "largest"), [(k, f"{lo:.6g}", f"{hi:.6g}") for k, (lo, hi) in ranges.items()],
            numeric=(1, 2))))
    if fractions:
        labels = {"direct": "direct averaging", "second": "second-order averaging",
                  "floquet_hover": "Floquet about hover", "floquet_orbit": "Floquet of the orbit (trusted)"}
        sections.append(_section("stable", "Stable fraction by method", table_html(
            ("method", "stable fraction of the ok points"),
            [(labels.get(k, k), "-" if v is None or v != v else f"{v:.3f}") for k, v in fractions.items()],
            numeric=(1,))))
    if figure is not None:
        sections.append(_section("locus", "Root locus", figure_html(
            figure, "Root locus of the direct-averaging eigenvalues along the first swept parameter",
            "The figure of flapdyn sweep --plot: direct-averaging eigenvalues [1/s] along the first swept "
            "parameter (grid) or coloured by it (zipped or random points).")))
    elif note:
        sections.append(_section("locus", "Root locus", f'<p class="note">{esc(note)}</p>'))
    if flyer is not None and model is not None:
        sections.append(_section("flyer", "Base flyer", kv_table(flyer_rows(flyer, model),
                                                                 caption="Before any point's overrides and trim")))
        sections.append(_section("sources", "Data sources", sources_html(flyer)))
    body = "\n".join(["<header>", *head, "</header>", *sections, _footer(argv)])
    return page(title, body, description=f"flapdyn parameter study of {summary['flyer']}")
