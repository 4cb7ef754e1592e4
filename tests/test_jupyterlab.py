"""Every chapter, run where students work: JupyterLab in a real browser.

SLOW (a few minutes: every chapter runs): one JupyterLab server (the pinned version,
127.0.0.1, a free port, a random token) serves copies of notebooks/*.ipynb from a temporary
folder, with settings, configuration and runtime folders of its own. Playwright drives the
system Chromium (no browser download; skipped with the reason where Chromium is missing,
``.ci/run`` installs it) in one page for the module. Each chapter is opened from the file
browser, run with the menu's Run > Run All Cells, as a student would, and checked once the
kernel is idle, in the manner of Galata (JupyterLab's own UI tests): every code cell ran, no
error output, at least as many rendered formulas, images and exercise feedback boxes as the
stored notebook has, its solution cells collapsed; chapter 6's explorer answers a slider.
Then the chapter is closed, which shuts its kernel down. A full-page screenshot of each
chapter goes to build/screenshots/. The counts of the stored notebook are made from its
JSON, independently of JupyterLab (:func:`formulas_in`, :func:`images_in`,
:func:`feedback_calls_in`).
"""

from __future__ import annotations

import ast
import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
SCREENSHOTS = ROOT / "build" / "screenshots"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]
EXPLORER = "06_parameter_studies.ipynb"  #: the chapter with the start-up explorer
RUN_TIMEOUT_S = 120  #: one chapter's Run All
#: an exercise heading of a chapter: "### Exercise 2.1: the reduced inertia"
EXERCISE = re.compile(r"^###\s+Exercise \d+\.\d+", re.MULTILINE)

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed "
                       "(apt-get install chromium; .ci/run does it)"),
]
sync_api = pytest.importorskip("playwright.sync_api",
                               reason="playwright is missing (pip install -e '.[test]')")


# --- what the stored notebook shows -----------------------------------------------------

#: the order in which JupyterLab picks the mime type to show from an output's bundle (the
#: ranks of @jupyterlab/rendermime's standard renderers; widgets come first)
SHOWN_FIRST = ["application/vnd.jupyter.widget-view+json", "text/html", "text/markdown",
               "text/latex", "image/svg+xml", "image/png", "image/jpeg", "image/gif",
               "application/javascript", "text/plain"]
IMAGES = {"image/svg+xml", "image/png", "image/jpeg", "image/gif"}
#: the exercise checks of derivation.check.exercises, each shown as a Feedback box
CHECKS = {"check_value", "check_expression", "check_choice"}
CODE = re.compile(r"^(`{3,}|~{3,}).*?^\1|`+[^`\n]*`+", re.MULTILINE | re.DOTALL)
MATH = re.compile(r"""
    \\\$                                       # an escaped dollar, no math
  | \$\$ (?:(?!\n[ \t]*\n).)+? \$\$            # display math, within one paragraph
  | \$ (?:(?!\n[ \t]*\n)[^$])+? \$             # inline math, within one paragraph
  | \\begin\{([a-z]+\*?)\} .+? \\end\{\1\}     # an environment outside dollars
""", re.VERBOSE | re.DOTALL | re.IGNORECASE)


def _text(value) -> str:
    return "".join(value) if isinstance(value, list) else str(value)


def _count_math(text: str) -> int:
    """Formulas MathJax typesets in ``text``: ``$...$``, ``$$...$$`` and bare
    ``\\begin{env}...\\end{env}``, none across a blank line or inside code."""
    text = CODE.sub(" ", text)
    return sum(1 for m in MATH.finditer(text) if not m.group(0).startswith("\\$"))


def _shown(output: dict) -> str | None:
    """The mime type JupyterLab shows for a display or result output."""
    data = output.get("data", {})
    return next((mime for mime in SHOWN_FIRST if mime in data), None)


def _source_hidden(cell: dict) -> bool:
    """Is the cell's source collapsed by its metadata (JupyterLab shows a placeholder)?"""
    return cell.get("metadata", {}).get("jupyter", {}).get("source_hidden") is True


def formulas_in(nb: dict) -> int:
    """Formulas of the stored notebook that JupyterLab typesets with MathJax.

    Counted: the math of every markdown cell, except those whose source is collapsed
    (``jupyter.source_hidden``), and of every output shown as text/markdown or text/latex
    (sympy's ``$\\displaystyle ...$`` is one), collapsed or not: after Run All every output
    shows (JupyterLab expands a cell's output when it runs). Each ``$...$`` or ``$$...$$``
    within a paragraph is one formula (MathJax makes one ``mjx-container`` of it), as is a
    ``\\begin{env}...\\end{env}`` outside dollars; an escaped ``\\$`` and dollars in code
    (backticks, fenced blocks) are not math. Math inside text/html outputs is not counted,
    so the count is a lower bound of what the page should show.
    """
    count = 0
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown" and not _source_hidden(cell):
            count += _count_math(_text(cell["source"]))
        for output in cell.get("outputs", []):
            mime = _shown(output)
            if mime in ("text/markdown", "text/latex"):
                count += _count_math(_text(output["data"][mime]))
    return count


def images_in(nb: dict) -> int:
    """Outputs of the stored notebook shown as an image (png, svg, jpeg, gif: the first
    shown mime type of the bundle, so a figure that also has HTML is not counted)."""
    return sum(_shown(output) in IMAGES
               for cell in nb["cells"] for output in cell.get("outputs", []))


def feedback_calls_in(nb: dict) -> int:
    """Calls of derivation.check.exercises' checks (:data:`CHECKS`) in the code cells: each
    one's Feedback is shown as a ``div.dhmu-feedback`` (its ``_repr_html_``)."""
    calls = 0
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        for node in ast.walk(ast.parse(_text(cell["source"]))):
            if isinstance(node, ast.Call):
                func = node.func
                name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", "")
                calls += name in CHECKS
    return calls


def solution_cells(nb: dict) -> list[int]:
    """Indices of the cells marked as solutions (nbgrader's ``solution: true``)."""
    return [i for i, cell in enumerate(nb["cells"])
            if cell.get("metadata", {}).get("nbgrader", {}).get("solution") is True]


def _where(nb: dict, index: int) -> str:
    lines = _text(nb["cells"][index]["source"]).strip().splitlines()
    return f"cell {index + 1} ({lines[0][:60] if lines else 'empty'!r})"


# --- the server and the browser ---------------------------------------------------------

@dataclass
class Lab:
    url: str
    token: str
    root: Path

    def api(self, path: str, method: str = "GET"):
        request = urllib.request.Request(f"{self.url}{path}", method=method,
                                         headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(request, timeout=10) as reply:
            body = reply.read()
        return json.loads(body) if body else None


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _settings(folder: Path) -> None:
    """User settings of the temporary server: no windowing (every cell is in the DOM, so
    it can be counted), no space after the last cell (a screenshot ends there), the kernel
    shut down with its notebook, no news or update checks (the network is closed)."""
    for plugin, values in {
        "notebook-extension/tracker": {"windowingMode": "none", "kernelShutdown": True,
                                       "scrollPastEnd": False},
        "apputils-extension/notification": {"fetchNews": "false", "checkForUpdates": False},
    }.items():
        path = folder / "@jupyterlab" / f"{plugin}.jupyterlab-settings"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(values), encoding="utf-8")


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    home = tmp_path_factory.mktemp("jupyterlab")
    root = home / "root"
    root.mkdir()
    for nb in NOTEBOOKS:
        shutil.copy2(nb, root / nb.name)
    _settings(home / "settings")
    env = dict(os.environ, JUPYTERLAB_SETTINGS_DIR=str(home / "settings"),
               JUPYTER_CONFIG_DIR=str(home / "config"), JUPYTER_DATA_DIR=str(home / "data"),
               JUPYTER_RUNTIME_DIR=str(home / "runtime"), JUPYTERLAB_WORKSPACES_DIR=str(
                   home / "workspaces"))
    port, token = _free_port(), secrets.token_hex(16)
    cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1",
           f"--port={port}", f"--IdentityProvider.token={token}",
           f"--ServerApp.root_dir={root}", "--LabApp.expose_app_in_browser=True"]
    if os.geteuid() == 0:
        cmd.append("--allow-root")
    log = home / "server.log"
    with log.open("wb") as out:
        server = subprocess.Popen(cmd, env=env, cwd=root, stdout=out,
                                  stderr=subprocess.STDOUT, start_new_session=True)
    lab = Lab(f"http://127.0.0.1:{port}", token, root)
    try:
        deadline = time.monotonic() + 60
        while True:
            assert server.poll() is None, f"jupyterlab exited:\n{log.read_text()}"
            try:
                lab.api("/api/status")
                break
            except OSError:
                assert time.monotonic() < deadline, f"no answer in 60 s:\n{log.read_text()}"
                time.sleep(0.2)
        yield lab
    finally:
        try:
            for kernel in lab.api("/api/kernels") or []:
                lab.api(f"/api/kernels/{kernel['id']}", method="DELETE")
        except OSError:
            pass
        os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait()


@pytest.fixture(scope="module")
def lab_page(lab):
    """JupyterLab in one browser page for the module (the app loads once: a load costs
    several CPU seconds); chapters are opened and closed in it."""
    with sync_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM, headless=True,
                                              args=CHROMIUM_ARGS)
        page = chromium.new_page(viewport={"width": 1280, "height": 900})
        page.set_default_timeout(60_000)
        page.goto(f"{lab.url}/lab?reset&token={lab.token}")
        page.locator("#filebrowser .jp-DirListing-item").first.wait_for()
        yield page
        chromium.close()


# --- one chapter, opened and run --------------------------------------------------------

#: the cells of the open notebook as JupyterLab's model has them (the app is exposed by
#: --LabApp.expose_app_in_browser): execution count and whether it is running
MODEL_CELLS = """() => {
  const panel = window.jupyterapp.shell.currentWidget;
  return panel.content.widgets.map(cell => ({
    type: cell.model.type,
    count: cell.model.type === 'code' ? cell.model.executionCount : null,
    busy: cell.model.executionState === 'running'
          || (cell.node.querySelector('.jp-InputPrompt')?.textContent.includes('*') ?? false),
  }));
}"""
#: is a cell's input, is its output collapsed: replaced by its placeholder, nothing of it
#: shown (with both collapsed, JupyterLab hides the output's placeholder too)
COLLAPSED = """cells => cells.map(i => {
  const cell = document.querySelectorAll('.jp-NotebookPanel .jp-Notebook .jp-Cell')[i];
  const shown = sel => [...cell.querySelectorAll(sel)].some(e => e.offsetParent !== null);
  return {input: shown('.jp-InputPlaceholder') && !shown('.jp-InputArea-editor'),
          output: !!cell.querySelector('.jp-OutputPlaceholder')
                  && !shown('.jp-OutputArea-output')};
})"""
#: the error outputs in JupyterLab's model of the notebook (collapsed outputs included):
#: [cell index, the error's last line]
ERRORS = """() => window.jupyterapp.shell.currentWidget.content.widgets.flatMap((cell, i) =>
  cell.model.type !== 'code' ? [] : cell.model.outputs.toJSON()
    .filter(out => out.output_type === 'error')
    .map(out => [i, `${out.ename}: ${out.evalue}`]))"""


@dataclass
class Chapter:
    path: Path
    nb: dict
    page: object
    collapsed_at_open: list[dict]
    execution_counts: list

    def count(self, selector: str, at_least: int = 0) -> int:
        """Elements in the notebook, after waiting up to 5 s for ``at_least`` of them
        (MathJax typesets the last outputs after they arrive)."""
        selector = f".jp-NotebookPanel .jp-Notebook {selector}"
        try:
            self.page.wait_for_function(
                "([sel, n]) => document.querySelectorAll(sel).length >= n",
                arg=[selector, at_least], timeout=5000, polling=100)
        except sync_api.TimeoutError:
            pass  # the caller reports the count
        return self.page.locator(selector).count()


def _wait_idle(page) -> None:
    page.locator("#jp-main-statusbar").get_by_text("Idle").wait_for()
    page.locator(".jp-NotebookPanel .jp-Notebook-ExecutionIndicator[data-status='idle']"
                 ).wait_for()


def _run_all(page) -> list:
    """Run > Run All Cells, wait until no cell is running, return the execution counts of
    the code cells."""
    page.locator(".lm-MenuBar-itemLabel", has_text=re.compile(r"^Run$")).click()
    page.locator(".lm-Menu-itemLabel", has_text=re.compile(r"^Run All Cells$")).click()
    page.wait_for_function(f"() => ({MODEL_CELLS})().some(c => c.busy)", timeout=10_000)
    page.wait_for_function(f"() => !({MODEL_CELLS})().some(c => c.busy)",
                           timeout=RUN_TIMEOUT_S * 1000, polling=200)
    _wait_idle(page)
    return [c["count"] for c in page.evaluate(MODEL_CELLS) if c["type"] == "code"]


def _screenshot(page, path: Path) -> None:
    """The whole notebook in one picture: the window made as tall as its content (the
    settings leave no scrolling past the last cell)."""
    scroller = page.locator(".jp-NotebookPanel .jp-WindowedPanel-outer")
    extra = scroller.evaluate("e => { e.scrollTop = 0; return e.scrollHeight - e.clientHeight; }")
    page.set_viewport_size({"width": 1280, "height": min(900 + extra, 16_000)})
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOTS / f"{path.stem}.png"), full_page=True)
    page.set_viewport_size({"width": 1280, "height": 900})


def _close(page) -> None:
    """Close the notebook's tab and discard its changes (the copy stays as stored)."""
    tab = page.locator("#jp-main-dock-panel .lm-TabBar-tab", has_text=".ipynb")
    if tab.count():
        tab.first.locator(".lm-TabBar-tabCloseIcon").click()
        discard = page.locator(".jp-Dialog button.jp-mod-accept.jp-mod-warn")
        try:
            discard.wait_for(timeout=5000)
            discard.click()
        except sync_api.TimeoutError:
            pass  # nothing to save
    page.locator(".jp-NotebookPanel").wait_for(state="detached")


@pytest.fixture(scope="module", params=NOTEBOOKS, ids=[nb.stem for nb in NOTEBOOKS])
def chapter(request, lab, lab_page):
    """The chapter opened from the file browser and run through the UI, its screenshot
    taken; afterwards it is closed without saving, which shuts its kernel down."""
    path, page = request.param, lab_page
    nb = json.loads(path.read_text(encoding="utf-8"))
    try:
        page.locator("#filebrowser .jp-DirListing-item",
                     has=page.get_by_text(path.name, exact=True)).dblclick()
        page.locator(".jp-NotebookPanel .jp-Notebook .jp-Cell").first.wait_for()
        assert page.locator(".jp-NotebookPanel").count() == 1, "another notebook is open"
        _wait_idle(page)
        cells = page.locator(".jp-NotebookPanel .jp-Notebook .jp-Cell").count()
        assert cells == len(nb["cells"]), (
            f"{path.name}: {cells} of {len(nb['cells'])} cells in the page (windowing?)")
        collapsed = page.evaluate(COLLAPSED, solution_cells(nb))
        counts = _run_all(page)
        _screenshot(page, path)
        yield Chapter(path, nb, page, collapsed, counts)
    finally:
        _close(page)
        for session in lab.api("/api/sessions") or []:
            if session["path"] == path.name:  # left by a failure before the tab closed
                lab.api(f"/api/sessions/{session['id']}", method="DELETE")


# --- the checks -------------------------------------------------------------------------

def test_the_kernel_imports_this_checkout(lab):
    """The copies are elsewhere; the kernel's Python finds ``derivation`` of this checkout."""
    spec = lab.api("/api/kernelspecs")["kernelspecs"]["python3"]["spec"]
    done = subprocess.run([spec["argv"][0], "-c", "import derivation; print(derivation.__file__)"],
                          cwd=lab.root, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert Path(done.stdout.strip()).resolve() == ROOT / "derivation" / "__init__.py"


def test_every_code_cell_ran(chapter):
    counts = chapter.execution_counts
    assert counts == list(range(1, len(counts) + 1)), (
        f"{chapter.path.name}: Run All did not run every code cell in order in a fresh "
        f"kernel (execution counts {counts})")


def test_no_error_output(chapter):
    """No cell raised: no error output in the notebook's model, none shown in the page."""
    errors = chapter.page.evaluate(ERRORS)
    shown = chapter.count('.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.error"]')
    assert not errors and not shown, f"{chapter.path.name}: " + "; ".join(
        f"{_where(chapter.nb, i)} raised {text}" for i, text in errors)


def test_formulas_render(chapter):
    expected = formulas_in(chapter.nb)
    assert expected > 0, f"{chapter.path.name} has no formulas"
    rendered = chapter.count("mjx-container", at_least=expected)
    assert rendered >= expected, (
        f"{chapter.path.name}: MathJax rendered {rendered} formulas, the notebook has "
        f"{expected}")
    assert chapter.count("mjx-merror") == 0, f"{chapter.path.name}: a LaTeX error"


def test_images_render(chapter):
    expected = images_in(chapter.nb)
    shown = chapter.count(".jp-OutputArea-output img", at_least=expected)
    assert shown >= expected, f"{chapter.path.name}: {shown} images, the notebook has {expected}"


def test_feedback_boxes_appear(chapter):
    expected = feedback_calls_in(chapter.nb)
    assert expected > 0, f"{chapter.path.name} has no exercise checks"
    shown = chapter.count(".jp-OutputArea-output .dhmu-feedback", at_least=expected)
    assert shown >= expected, (
        f"{chapter.path.name}: {shown} feedback boxes for {expected} check calls")


def test_solutions_collapsed(chapter):
    """Every solution cell opens with its source and output collapsed (metadata
    jupyter.source_hidden / outputs_hidden); its source stays collapsed when it runs (its
    output shows: JupyterLab's CodeCell.execute expands the output of a cell it runs)."""
    name, nb = chapter.path.name, chapter.nb
    solutions = solution_cells(nb)
    exercises = sum(len(EXERCISE.findall(_text(c["source"])))
                    for c in nb["cells"] if c["cell_type"] == "markdown")
    assert solutions or not exercises, (
        f"{name}: {exercises} exercises but no cell marked as a solution "
        "(metadata nbgrader.solution = true)")
    for i, state in zip(solutions, chapter.collapsed_at_open, strict=True):
        assert state["input"], f"{name}, {_where(nb, i)}: source shown when opened"
        if nb["cells"][i].get("outputs"):
            assert state["output"], f"{name}, {_where(nb, i)}: output shown when opened"
    after_run = chapter.page.evaluate(COLLAPSED, solutions)
    for i, state in zip(solutions, after_run, strict=True):
        assert state["input"], f"{name}, {_where(nb, i)}: source shown after Run All"


#: the explorer's reported state: its status line and its figure (the image of its cell)
EXPLORER_STATE = """() => {
  const slider = document.querySelector('.jp-NotebookPanel .widget-slider');
  const area = slider.closest('.jp-OutputArea');
  const label = [...area.querySelectorAll('.widget-label')]
    .find(e => e.textContent.startsWith('final speed'));
  return [label?.textContent, area.querySelector('.jp-RenderedImage img')?.src];
}"""


@pytest.mark.parametrize("chapter", [ROOT / "notebooks" / EXPLORER], indirect=True,
                         ids=[Path(EXPLORER).stem])
def test_explorer_slider_redraws(chapter):
    """A slider of the start-up explorer, moved with the keyboard, changes the reported
    final speed and the figure within 2 s."""
    page = chapter.page
    before = page.evaluate(EXPLORER_STATE)
    assert all(before), f"{EXPLORER}: no explorer status line or figure ({before})"
    handle = page.locator(".jp-NotebookPanel .widget-slider .noUi-handle").first  # i_g
    handle.focus()
    page.keyboard.press("PageUp")
    try:
        page.wait_for_function(
            f"""([text, src]) => {{
              const [now, img] = ({EXPLORER_STATE})();
              return now !== text && img !== src;
            }}""", arg=before, timeout=2000)
    except sync_api.TimeoutError:
        now = page.evaluate(EXPLORER_STATE)
        pytest.fail(f"{EXPLORER}: 2 s after PageUp on the gear ratio slider the explorer "
                    f"still reports {now[0]!r} (before: {before[0]!r}), figure "
                    f"{'unchanged' if now[1] == before[1] else 'redrawn'}")


def test_the_stored_counts():
    """The counting rules of formulas_in, images_in and feedback_calls_in on a made-up
    notebook."""
    markdown = ("Inline $a$, display $$b$$, an \\$5 note, `code $c$`, and\n"
                "\\begin{align} d \\end{align}; a lone $ sign\n\nends no formula $e$.")
    nb = {"cells": [
        {"cell_type": "markdown", "metadata": {}, "source": markdown},
        {"cell_type": "markdown", "metadata": {"jupyter": {"source_hidden": True}},
         "source": "$f$"},
        {"cell_type": "code", "metadata": {}, "source": "fb = check_value(1, 1, name='x')\nfb",
         "outputs": [
             {"output_type": "execute_result", "data": {"text/latex": "$\\displaystyle g$",
                                                        "text/plain": "g"}},
             {"output_type": "display_data", "data": {"text/html": "$h$", "image/png": "",
                                                      "text/plain": ""}},
             {"output_type": "display_data", "data": {"image/png": "", "text/plain": ""}},
         ]},
        {"cell_type": "code", "metadata": {}, "outputs": [],
         "source": "from derivation.check import exercises\nexercises.check_expression('a', 'a')\n"
                   "check_choice('b', 'b', name='q', explanations={})"},
    ]}
    assert formulas_in(nb) == 5  # a, b, d, e (markdown), g (latex); not c, f, h
    assert images_in(nb) == 1  # the second display shows its HTML
    assert feedback_calls_in(nb) == 3
