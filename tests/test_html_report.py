"""`--html` reports of analyze, simulate and sweep (interfaces/html_report.py): one self-contained
file that parses as HTML, loads nothing from outside, embeds images that decode, and shows the
same verdict and numbers as `--json` and the terminal report, with the command line and version
that made it; output-path errors are one line with exit code 2."""

import base64
import html
import json
import math
import re
from html.parser import HTMLParser
from xml.etree import ElementTree

import pytest

import flapdyn
from flapdyn.interfaces.cli import main
from unwritable import unwritable_folder

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}


class Page(HTMLParser):
    """Tags with their attributes, the text of every element with an id, and nesting errors."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.tags, self.errors, self.stack, self.by_id, self.text = [], [], [], {}, []
        self.doctype = None
        self.feed(text)
        self.close()
        if self.stack:
            self.errors.append(f"unclosed: {[t for t, _ in self.stack]}")

    def handle_decl(self, decl):
        self.doctype = decl

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append((tag, attrs))
        if tag not in VOID:
            self.stack.append((tag, attrs.get("id")))

    def handle_startendtag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1][0] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1][0] if self.stack else 'nothing'}")
            return
        self.stack.pop()

    def handle_data(self, data):
        self.text.append(data)
        for _, ident in self.stack:
            if ident:
                self.by_id[ident] = self.by_id.get(ident, "") + data

    def all_text(self) -> str:
        return re.sub(r"\s+", " ", "".join(self.text))

    def cells(self) -> list[str]:
        return [c.strip() for c in re.findall(r"<td[^>]*>(.*?)</td>", self.source, flags=re.S)]


def parse(path) -> Page:
    text = path.read_text(encoding="utf-8")
    page = Page(text)
    page.source = text
    assert page.errors == [], page.errors
    return page


def check_self_contained(page: Page) -> list[bytes]:
    """No script, no stylesheet link, no external reference; returns the decoded images."""
    assert page.doctype and page.doctype.lower() == "doctype html"
    names = [t for t, _ in page.tags]
    assert "script" not in names and "link" not in names and "iframe" not in names
    assert any(t == "meta" and a.get("name") == "viewport" for t, a in page.tags)
    assert names.count("style") == 1 and "@media print" in page.source and "@media (max-width" in page.source
    assert not re.search(r"url\(\s*['\"]?(https?:)?//", page.source)
    assert not re.search(r"@import", page.source)
    images = []
    for tag, attrs in page.tags:
        for key in ("src", "href", "srcset", "data", "action", "poster"):
            value = attrs.get(key)
            if value is None:
                continue
            assert not re.match(r"\s*(https?:)?//", value), (tag, key, value[:80])
            if key == "href":
                assert value.startswith("#"), value
            if key == "src":
                assert value.startswith("data:"), value[:80]
        if tag == "img":
            assert attrs.get("alt")
            images.append(decode_image(attrs["src"]))
    return images


def decode_image(uri: str) -> bytes:
    head, data = uri.split(",", 1)
    assert head in ("data:image/svg+xml;base64", "data:image/png;base64"), head
    raw = base64.b64decode(data, validate=True)
    if head.startswith("data:image/png"):
        assert raw.startswith(b"\x89PNG\r\n\x1a\n") and len(raw) > 1000
        return raw
    root = ElementTree.fromstring(raw)
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert float(root.get("width").removesuffix("pt")) > 0 and float(root.get("height").removesuffix("pt")) > 0
    for element in root.iter():
        for key, value in element.attrib.items():
            if key.endswith("href"):
                assert value.startswith("#"), value       # only references inside the figure
    assert len(root.findall(".//{http://www.w3.org/2000/svg}path")) > 10
    return raw


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def analyzed(tmp_path_factory):
    """`flapdyn analyze --json --html R.html` (one run: the JSON and the page from the same
    numbers) and the terminal report of the same flyer."""
    import contextlib
    import io

    path = tmp_path_factory.mktemp("html") / "report.html"
    argv = ["analyze", "--json", "--html", str(path)]
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(argv) == 0
    data = json.loads(buffer.getvalue())
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert main(["analyze"]) == 0
    return path, data, text.getvalue(), argv


def test_analyze_html_is_one_self_contained_file(analyzed):
    path, data, _, _ = analyzed
    assert data["html"] == str(path)
    page = parse(path)
    images = check_self_contained(page)
    assert len(images) == 2 + len(data["averaged"]["modes"])     # rates, multipliers, one phasor diagram per mode
    for section in ("flyer", "sources", "trim", "derivatives", "averaged", "methods", "modes", "warnings"):
        assert any(a.get("id") == section for _, a in page.tags), section


def test_analyze_html_shows_the_verdict_and_numbers_of_the_json(analyzed):
    path, data, text, argv = analyzed
    page = parse(path)
    verdict = data["verdict"]["text"]
    assert re.sub(r"\s+", " ", page.by_id["verdict"]).strip() == f"Verdict: {verdict}"
    assert verdict in page.all_text()
    cells = [html.unescape(c) for c in page.cells()]
    # trim
    assert f"alpha_m {data['trim']['alpha_m_deg']:.3f} deg" in page.all_text()
    # derivatives: dimensional and nondimensional, row by row
    dim, nd = data["derivatives"]["dimensional"], data["derivatives"]["nondimensional"]
    for name in data["derivatives"]["order"]:
        i = cells.index(name)
        row = [abs(v) for k, v in dim.items() if k[0] == name[0]]
        shown = 0.0 if abs(dim[name]) < 1e-10 * max(row) else dim[name]
        assert cells[i + 1] == f"{shown:.5g}" and cells[i + 2] == data["derivatives"]["units"][name]
        assert float(cells[i + 3]) == pytest.approx(nd[name], rel=1e-4, abs=1e-9 * max(map(abs, nd.values())))
    # the averaged eigenvalues and every method's rates
    for lam in data["averaged"]["eigenvalues"]:
        assert any(c.startswith(f"{lam['re']:.4g}") for c in cells), lam
    orbit = data["verdict"]["by_method"]["floquet_periodic_orbit"]
    lead = max(r["re"] for r in orbit["rates"])
    assert f"{lead:+.4g}" in page.all_text()
    assert data["second_order"]["pitch_stiffness"] == pytest.approx(float(
        re.search(r"k_theta = ([-+0-9.e]+) 1/s\^2", page.all_text()).group(1)), rel=1e-3)
    # the page's lines are the terminal report's
    for line in text.splitlines():
        if line.startswith(("Trim (", "Direct averaging:", "Routh-Hurwitz", "Averaging validity:", "Verdict:")):
            assert line.removeprefix("Verdict: ") in page.all_text(), line


def test_analyze_html_says_what_made_it(analyzed):
    path, data, _, argv = analyzed
    page = parse(path)
    assert page.by_id["command"] == "flapdyn " + " ".join(argv)
    assert flapdyn.__version__ in page.by_id["made-by"]
    assert re.search(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d", page.by_id["made-by"])
    # the flyer and its sources: the data file, each citation of its [sources] table
    assert data["flyer"]["data_file"] in page.all_text()
    refs = flapdyn.load_flyer("hawkmoth").sources["references"]
    assert refs and all(text in page.all_text() for text in refs.values())


def test_every_value_is_escaped(tmp_path, capsys):
    from flapdyn.interfaces.html_report import analysis_html
    from flapdyn.studies.report import analyze

    flyer = flapdyn.load_flyer("hawkmoth")
    an = analyze(flyer, stability=False, notes=("<script>alert('x')</script> & more",))
    text = analysis_html(an, argv=["analyze", "--mass", "<b>"])
    assert "<script>" not in text and "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; more" in text
    assert "flapdyn analyze --mass &#x27;&lt;b&gt;&#x27;" in text
    path = tmp_path / "r.html"
    path.write_text(text, encoding="utf-8")
    page = parse(path)
    check_self_contained(page)
    # without Floquet: direct averaging's verdict, no multiplier figure
    assert "by direct averaging (no Floquet analysis: --no-floquet)" in page.by_id["verdict"]
    assert not any(a.get("id") == "methods" for _, a in page.tags)


def test_analyze_text_report_names_the_html_file(tmp_path, capsys):
    path = tmp_path / "r.htm"
    path.write_text("old")
    code, out, err = run(capsys, "analyze", "--no-floquet", "--html", str(path), "--overwrite")
    assert code == 0 and err == "" and out.endswith(f"HTML report: {path}\n")
    assert path.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")


def test_the_stability_figures_carry_the_numbers():
    import numpy as np

    from flapdyn.errors import InputError
    from flapdyn.interfaces import plots
    from flapdyn.studies.report import analyze

    an = analyze(flapdyn.load_flyer("hawkmoth"))
    st = an.stability
    rates = plots.plot_rates(an)
    assert set(rates.points) == {m.key for m in st.methods if m.rates is not None}
    assert np.allclose(rates.points["direct_averaging"].get_xdata(), np.real(st.methods[0].rates))
    assert rates.ax.get_xlim()[1] > max(float(np.max(np.real(m.rates))) for m in st.methods if m.rates is not None)
    mult = plots.plot_multipliers(an)
    assert np.allclose(mult.points["floquet_periodic_orbit"].get_xdata(), st.orbit.multipliers.real)
    assert np.allclose(mult.points["floquet_ltp_hover"].get_ydata(), st.ltp.multipliers.imag)
    T = st.orbit.period
    assert np.allclose(mult.points["direct_averaging"].get_xdata(), np.exp(np.asarray(st.methods[0].rates) * T).real)
    x, y = mult.unit_circle.get_data()
    assert np.allclose(np.hypot(x, y), 1.0)
    arrows = plots.plot_mode_shape(an.averaged.modes[0])
    assert set(arrows) == {"u", "w", "q", "theta"}
    assert len(plots.figure_for_modes(an).axes) == len(an.averaged.modes)
    with pytest.raises(InputError, match="stability=True"):
        plots.plot_multipliers(analyze(flapdyn.load_flyer("hawkmoth"), stability=False))
    import matplotlib.pyplot as plt
    plt.close("all")


@pytest.mark.parametrize("command", [("analyze",), ("simulate", "--cycles", "2"),
                                     ("sweep", "--grid", "kinematics.frequency=26,27", "--out", "{tmp}/s.zarr")])
@pytest.mark.parametrize("name, message", [
    ("missing/r.html", "--html = '{tmp}/missing/r.html': the folder '{tmp}/missing' does not exist"),
    ("r.txt", "--html = '{tmp}/r.txt': the file name must end in .html or .htm"),
    ("old.html", "--html = '{tmp}/old.html': exists; pass --overwrite to replace it, or choose another name"),
    ("folder.html", "--html = '{tmp}/folder.html': is a folder; give a file name"),
])
def test_html_path_errors_are_one_line_with_exit_code_2(capsys, tmp_path, command, name, message):
    (tmp_path / "old.html").write_text("old")
    (tmp_path / "folder.html").mkdir()
    argv = [a.replace("{tmp}", str(tmp_path)) for a in command]
    code, out, err = run(capsys, *argv, "--html", str(tmp_path / name))
    assert code == 2 and out == ""
    assert err == f"flapdyn: error: {message.replace('{tmp}', str(tmp_path))}\n"
    assert (tmp_path / "old.html").read_text() == "old" and not (tmp_path / "s.zarr").exists()


@pytest.mark.parametrize("command", [("analyze",), ("simulate",), ("sweep", "--grid", "kinematics.frequency=26")])
def test_an_unwritable_html_folder_is_refused_before_the_work(capsys, tmp_path, command):
    folder = unwritable_folder()
    argv = list(command) + (["--out", str(tmp_path / "s.zarr")] if command[0] == "sweep" else [])
    code, out, err = run(capsys, *argv, "--html", str(folder / "r.html"))
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith(f"flapdyn: error: --html = '{folder}/r.html': cannot be written: the folder '{folder}' is "
                          "not writable (")


def test_help_texts_name_the_html_option(capsys):
    for command in ("analyze", "simulate", "sweep"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        out = capsys.readouterr().out
        assert "--html FILE.html" in out and "self-contained HTML" in re.sub(r"-\s+", "-", re.sub(r"\s+", " ", out))


def test_simulate_html_shows_the_run_of_the_json(tmp_path, capsys):
    path = tmp_path / "sim.html"
    argv = ["simulate", "--cycles", "3", "--theta0-deg", "2", "--json", "--html", str(path)]
    code, out, err = run(capsys, *argv)
    assert code == 0
    data = json.loads(out)
    assert data["html"] == str(path)
    page = parse(path)
    images = check_self_contained(page)
    assert len(images) == 1
    assert re.sub(r"\s+", " ", page.by_id["verdict"]).strip() == f"Status: {data['status_text']}"
    assert page.by_id["command"] == "flapdyn " + " ".join(argv)
    assert flapdyn.__version__ in page.by_id["made-by"]
    cells = page.cells()
    for k in range(3):          # the cycle-mean table: every wingbeat of a 3-wingbeat run
        i = cells.index(str(k))
        assert cells[i + 1] == f"{data['cycle_means']['u'][k]:.4g}"
        assert cells[i + 4] == f"{math.degrees(data['cycle_means']['theta'][k]):.4g}"
    assert "Taha, H. E., Hajj, M. R. &amp; Nayfeh" in page.source       # the flyer's sources


def test_simulate_text_report_names_the_html_file(tmp_path, capsys):
    path = tmp_path / "sim.html"
    code, out, err = run(capsys, "simulate", "--cycles", "2", "--no-averaged", "--html", str(path))
    assert code == 0 and out.endswith(f"  report: {path}\n") and path.is_file()


def test_sweep_html_is_a_summary_with_the_root_locus(tmp_path, capsys):
    pytest.importorskip("distributed")
    pytest.importorskip("zarr")
    path = tmp_path / "study.html"
    argv = ["sweep", "--grid", "kinematics.frequency=24:32:3", "--level", "averaged", "--no-progress", "--workers", "1",
            "--out", str(tmp_path / "study.zarr"), "--json", "--html", str(path)]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    data = json.loads(out)
    assert data["html"] == str(path)
    page = parse(path)
    assert len(check_self_contained(page)) == 1                       # the root locus
    assert page.by_id["command"] == "flapdyn " + " ".join(argv)
    fraction = data["stable_fraction"]["direct"]
    assert f"{fraction:.3f} of the {data['ok']} ok points are stable by direct averaging" in page.by_id["verdict"]
    assert data["design"] in page.all_text()
