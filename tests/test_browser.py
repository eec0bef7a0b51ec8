"""The HTML report of `flapdyn analyze --html` (and of `simulate --html`), and a page of the built
documentation site, in a real browser: headless Chromium (the system package, /usr/bin/chromium)
driven by Playwright. Each page must render without console or page errors and without asking
the network for anything, every figure must have loaded, the verdict must be there, a phone-sized
viewport must not scroll sideways, and printing must work; screenshots are kept as test
artifacts (in $FLAPDYN_TEST_ARTIFACTS when set, else the test's tmp_path; the paths are printed).

Skipped, with the reason, where Playwright or Chromium is missing, unless FLAPDYN_REQUIRE_BROWSER=1
(CI), where that is a failure. The site's page is $FLAPDYN_DOCS_HTML, else docs/_build/html/index.html;
that test skips when it is not built. Playwright's own browser download is never used
(`pip install playwright` fetches none; do not run `playwright install`).
"""

import contextlib
import io
import json
import os
from pathlib import Path

import pytest

from flapdyn.interfaces.cli import main

CHROMIUM = os.environ.get("FLAPDYN_CHROMIUM", "/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
DESKTOP = {"width": 1280, "height": 900}
PHONE = {"width": 390, "height": 844}
ROOT = Path(__file__).resolve().parents[1]


def _unavailable(reason: str):
    if os.environ.get("FLAPDYN_REQUIRE_BROWSER") == "1":
        pytest.fail(f"FLAPDYN_REQUIRE_BROWSER=1 but {reason}", pytrace=False)
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("Playwright for Python is not installed (pip install playwright; no `playwright install` "
                     "needed: the system Chromium is used)")
    if not (os.path.isfile(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        _unavailable(f"no Chromium at {CHROMIUM} (Debian: apt-get install chromium; or set FLAPDYN_CHROMIUM)")
    with sync_playwright() as p:
        try:
            b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        except Exception as exc:       # a broken install is reported like a missing one
            _unavailable(f"Chromium at {CHROMIUM} does not start: {str(exc).splitlines()[0]}")
        yield b
        b.close()


@pytest.fixture
def artifacts(tmp_path):
    folder = Path(os.environ.get("FLAPDYN_TEST_ARTIFACTS") or tmp_path)
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _command(argv) -> dict:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(argv) == 0
    return json.loads(out.getvalue())


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reports")
    analysis = folder / "analysis.html"
    simulation = folder / "simulation.html"
    return {"analysis": (analysis, _command(["analyze", "--json", "--html", str(analysis)])["verdict"]["text"],
                         "Verdict: "),
            "simulation": (simulation, _command(["simulate", "--cycles", "3", "--theta0-deg", "2", "--json",
                                                 "--html", str(simulation)])["status_text"], "Status: ")}


class Visit:
    """One page in one viewport, with every console message, page error and request recorded;
    requests for anything but the page's own file (and data: URIs) are blocked and recorded."""

    def __init__(self, browser, url: str, viewport: dict, *, allowed_root: Path):
        self.context = browser.new_context(viewport=viewport, device_scale_factor=1)
        self.page = self.context.new_page()
        self.console, self.errors, self.blocked, self.failed = [], [], [], []
        self.page.on("console", lambda m: self.console.append((m.type, m.text)))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("requestfailed", lambda r: self.failed.append(r.url))
        root = allowed_root.resolve().as_uri()

        def route(r):
            url = r.request.url
            if url.startswith("data:") or url.startswith(root):
                r.continue_()
            else:
                self.blocked.append(url)
                r.abort()
        self.page.route("**/*", route)
        self.page.goto(url, wait_until="load")

    def close(self):
        self.context.close()

    def check_clean(self):
        errors = [text for kind, text in self.console if kind == "error"]
        hint = (" (pydata-sphinx-theme on a first visit: set html_context = {'default_mode': 'light'} in docs/conf.py)"
                if any("invalid theme mode" in e for e in errors) else "")
        assert errors == [] and self.errors == [], (f"console errors {errors}, page errors {self.errors}, blocked "
                                                    f"requests {self.blocked}{hint}")
        assert self.failed == [], f"failed requests {self.failed}"

    def images(self) -> list:
        return self.page.evaluate("""() => Array.from(document.images).map(i => ({
            src: i.currentSrc.slice(0, 40), complete: i.complete, w: i.naturalWidth, h: i.naturalHeight,
            shown: i.getBoundingClientRect().width}))""")

    def inline_svgs(self) -> list:
        """Size of each outermost inline <svg> that is rendered (not display: none)."""
        return self.page.evaluate("""() => Array.from(document.querySelectorAll('svg')).filter(
            s => s.ownerSVGElement === null && s.getClientRects().length > 0).map(s => {
            const r = s.getBoundingClientRect(); return {w: r.width, h: r.height}; })""")

    def load_images(self):
        """Load lazy images too and wait until every image has loaded or failed."""
        self.page.evaluate("""async () => { const all = Array.from(document.images);
            all.forEach(i => { i.loading = 'eager'; });
            await Promise.all(all.map(i => i.decode().catch(() => null))); }""")

    def check_figures(self, at_least: int = 0):
        self.load_images()
        images, svgs = self.images(), self.inline_svgs()
        assert len(images) + len(svgs) >= at_least, (images, svgs)
        for img in images:
            assert img["complete"] and img["w"] > 0 and img["h"] > 0, img
        for svg in svgs:
            assert svg["w"] > 0 and svg["h"] > 0, svg
        return images, svgs

    def overflow(self) -> dict:
        return self.page.evaluate("""() => ({inner: window.innerWidth,
            doc: document.documentElement.scrollWidth, body: document.body.scrollWidth})""")

    def screenshot(self, path: Path) -> Path:
        self.page.screenshot(path=str(path), full_page=True)
        print(f"screenshot: {path}")
        return path


@pytest.mark.parametrize("kind", ["analysis", "simulation"])
def test_the_html_report_renders_in_chromium(browser, reports, artifacts, kind):
    path, verdict, label = reports[kind]
    shots = []
    for name, viewport in (("desktop", DESKTOP), ("phone", PHONE)):
        visit = Visit(browser, path.as_uri(), viewport, allowed_root=path.parent)
        try:
            visit.check_clean()
            assert visit.blocked == []                 # self-contained: nothing asked of the network
            images, _ = visit.check_figures(at_least=1)
            assert all(i["src"].startswith("data:image/") and i["shown"] > 0 for i in images)
            text = " ".join(visit.page.inner_text("#verdict").split())
            assert text == f"{label}{verdict}"
            assert visit.page.is_visible("#verdict") and visit.page.inner_text("#command").startswith("flapdyn ")
            if name == "phone":
                sizes = visit.overflow()
                assert sizes["doc"] <= sizes["inner"] and sizes["body"] <= sizes["inner"], sizes
            shots.append(visit.screenshot(artifacts / f"{kind}-report-{name}.png"))
            if name == "desktop":              # print: the @media print rules apply and a PDF comes out
                visit.page.emulate_media(media="print")
                assert visit.page.evaluate("() => getComputedStyle(document.querySelector('nav.toc')).display") \
                    == "none"
                pdf = visit.page.pdf(format="A4")
                assert pdf.startswith(b"%PDF") and len(pdf) > 10_000
                (artifacts / f"{kind}-report.pdf").write_bytes(pdf)
                visit.check_clean()
        finally:
            visit.close()
    assert all(p.stat().st_size > 10_000 for p in shots)


def _docs_page() -> Path:
    given = os.environ.get("FLAPDYN_DOCS_HTML")
    return Path(given) if given else ROOT / "docs" / "_build" / "html" / "index.html"


def test_a_page_of_the_built_docs_site_renders_in_chromium(browser, artifacts):
    page = _docs_page()
    if not page.is_file() and os.environ.get("FLAPDYN_DOCS_HTML"):
        pytest.fail(f"FLAPDYN_DOCS_HTML names {page}, which does not exist", pytrace=False)
    if not page.is_file():
        pytest.skip(f"the documentation site is not built ({page} missing; build it with "
                    "`python -m sphinx -W --keep-going -b html docs docs/_build/html`, or set FLAPDYN_DOCS_HTML)")
    root = next((d for d in (page.parent, *list(page.parent.parents)[:3]) if (d / "_static").is_dir()), page.parent)
    # the page, and the gallery's first example next to it: its figures were made at build time
    example = root / "auto_examples" / "plot_1_hawkmoth_report.html"
    pages = [(page, 0)] + ([(example, 1)] if example.is_file() and example != page else [])
    for (shown, figures), (name, viewport) in [(p, v) for p in pages for v in (("desktop", DESKTOP), ("phone", PHONE))]:
        visit = Visit(browser, shown.resolve().as_uri(), viewport, allowed_root=root)
        try:
            visit.check_clean()
            assert visit.blocked == [], f"the page asks the network for {visit.blocked} (the site must work offline)"
            visit.check_figures(at_least=figures)
            assert visit.page.title().strip()
            assert visit.page.locator("h1").count() >= 1 and visit.page.locator("h1").first.inner_text().strip()
            if name == "phone":
                sizes = visit.overflow()
                assert sizes["doc"] <= sizes["inner"], sizes
            visit.screenshot(artifacts / f"docs-{shown.stem}-{name}.png")
        finally:
            visit.close()
