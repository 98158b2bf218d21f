"""The validation report: structure and numbers, escaping, atomic replacement, browser.

Real validations of a few pendulums (each takes milliseconds); the report is read back as a
user would: results.json parsed, the HTML parsed with html.parser, every link followed to
a file, and the pages opened in Debian's headless Chromium.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import shutil
import sys
from html.parser import HTMLParser
from pathlib import Path

import mujoco
import numpy as np
import pytest

import labs
from labs.engine import compare
from labs.engine.errors import InputError
from labs.engine.simulate import simulate, state_of
from labs.report import write_report
from labs.report.invariants import invariants
from labs.report.pages import fitted, number, resolution, rich

SYSTEMS = ("simple_pendulum", "spherical_pendulum")
WALL = 1.25


@pytest.fixture(scope="module")
def validations(registry):
    return [compare.validate(registry.get(name)) for name in SYSTEMS]


@pytest.fixture(scope="module")
def report(validations, tmp_path_factory) -> Path:
    return write_report(validations, tmp_path_factory.mktemp("r") / "report", wall_time=WALL)


class Page(HTMLParser):
    """Links, table rows (cell texts) and the text of one HTML file."""

    def __init__(self, path: Path) -> None:
        super().__init__(convert_charrefs=True)
        self.links: list[str] = []
        self.rows: list[list[str]] = []
        self.text: list[str] = []
        self.tags: list[str] = []
        self._cell: list[str] | None = None
        self.feed(path.read_text(encoding="utf-8"))
        self.close()

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for key, value in attrs:
            if key in ("href", "src") and value:
                self.links.append(value)
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.rows[-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data):
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)

    @property
    def all_text(self) -> str:
        return "".join(self.text)


def _shown_text(markup: str) -> str:
    """The text a browser shows of an HTML fragment (its character data, in order)."""
    parts: list[str] = []
    parser = HTMLParser(convert_charrefs=True)
    parser.handle_data = parts.append  # type: ignore[method-assign]
    parser.feed(markup)
    parser.close()
    return "".join(parts)


def _files(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


# ---- structure and numbers ---------------------------------------------------------------


def test_results_json_is_the_validate_json_document(report, validations):
    document = json.loads((report / "results.json").read_text())
    expected = json.loads(
        json.dumps(
            {
                "passed": all(v.passed for v in validations),
                "systems": [v.to_json() for v in validations],
            }
        )
    )
    assert {k: document[k] for k in expected} == expected
    # only added fields beside it
    assert set(document) - set(expected) == {"report"}
    assert document["report"]["mujoco"] == mujoco.__version__
    # the version of the code that ran, as `dynlab --version` prints it (a checkout too,
    # which importlib.metadata knows nothing of)
    assert document["report"]["dynlab"] == labs.__version__ != "unknown"
    assert document["report"]["wall_time"] == WALL
    assert document["report"]["pages_time"] is None  # write_report measures no time
    if _view_available():
        assert document["report"]["problems"] == []


def test_index_has_a_row_per_system_and_quantity_with_its_numbers(report, validations):
    page = Page(report / "index.html")
    rows = {(r[0], r[2]): r for r in page.rows if len(r) == 10}
    for v in validations:
        for q in v.run.quantities:
            row = rows[(v.run.system, q.name)]
            assert row[1] == v.to_json()["section"]
            # values with the digits the tolerance resolves, error and tolerance 2 digits
            shown = resolution(q.to_json())
            assert row[3] == fitted(q.predicted, shown) and row[4] == fitted(q.simulated, shown)
            assert float(row[3]) == pytest.approx(q.predicted, abs=shown / 5)
            assert float(row[4]) == pytest.approx(q.simulated, abs=shown / 5)
            assert row[6] == f"{q.error:.2g}" and row[8] == f"{q.tolerance:.2g}"
            assert row[9] == ("pass" if q.passed else "FAIL")
    total = sum(len(v.run.quantities) for v in validations)
    assert f"{total} of {total} quantities pass" in page.all_text
    assert mujoco.__version__ in page.all_text and "1.25 s" in page.all_text


def test_every_link_resolves_to_a_file_in_the_report(report):
    pages = sorted(report.rglob("*.html"))
    assert {p.name for p in pages} >= {"index.html", *(f"{n}.html" for n in SYSTEMS)}
    checked = 0
    for path in pages:
        if path.name == "view.html":
            continue  # the meshcat page: inlined scripts, checked in the browser test
        page = Page(path)
        for link in page.links:
            if link.startswith("#"):  # the index's contents: an id on the same page
                assert f'id="{link[1:]}"' in path.read_text(), (path, link)
                continue
            assert "://" not in link and not link.startswith("//"), (path, link)
            target = (path.parent / link.split("#")[0]).resolve()
            assert target.is_file(), (path, link)
            assert report.resolve() in target.parents
            checked += 1
    assert checked > 10


def test_system_page_shows_parameters_model_comparison_and_plots(report, validations, registry):
    v = validations[0]
    system = registry.get(v.run.system)
    page = Page(report / "systems" / f"{v.run.system}.html")
    by_first = {r[0]: r for r in page.rows if r}
    for name, value in v.run.parameters.items():
        assert by_first[name][1] == number(value)
    model = v.run.trajectories[0].model
    assert by_first["integrator"][1] == "RK4" == v.run.integrator
    assert by_first["timestep"][1] == f"{model.opt.timestep:.6g} s"
    assert by_first["friction cone"][1] == "PYRAMIDAL"
    for q in system.quantities:
        row = by_first[q.name]
        # the reason as shown: its TeX typeset (rich), read back as text
        assert row[-1] == _shown_text(rich(q.reason)).strip() and row[-2] == "pass"
    images = [link for link in page.links if link.endswith(".svg")]
    assert "simple_pendulum/convergence.svg" in images
    assert "simple_pendulum/sweep.svg" in images  # the declared report_sweep
    assert any("invariant" in link for link in images)
    for link in images:
        svg = (report / "systems" / link).read_text()
        assert svg.lstrip().startswith("<?xml") and "<svg" in svg
        assert not re.search(r'(href|src)="(https?:)?//', svg)  # no remote resource


def test_failing_quantities_are_written_and_marked(registry, tmp_path):
    """Euler at the RK4 step misses the RK4-derived tolerances: a real failure."""
    system = registry.get("simple_pendulum")
    failing = compare.ValidationResult(
        compare.run(system, integrator="Euler"), compare.convergence(system, integrator="Euler")
    )
    assert not failing.passed
    out = write_report([failing], tmp_path / "r", wall_time=0.5)
    document = json.loads((out / "results.json").read_text())
    assert document["passed"] is False
    index = Page(out / "index.html")
    failed = [r for r in index.rows if len(r) == 10 and r[9] == "FAIL"]
    assert {r[2] for r in failed} == {q.name for q in failing.run.quantities if not q.passed}
    assert "FAIL" in Page(out / "systems" / "simple_pendulum.html").all_text


def test_informational_quantities_are_shown_apart_and_not_counted(registry, tmp_path):
    """The struck ball's speed_ratio (the gap to the textbook's 5/7) is informational:
    its row reads informational, carries the class "informational" on the index and on the
    system's page, and the index's count leaves it out."""
    system = registry.get("struck_ball")
    validation = compare.ValidationResult(compare.run(system), compare.convergence(system))
    informational = {q.name for q in validation.run.quantities if not q.graded}
    assert informational == {"speed_ratio"}
    out = write_report([validation], tmp_path / "r", wall_time=0.5)
    index = Page(out / "index.html")
    assert {r[2] for r in index.rows if len(r) == 10 and r[9] == "informational"} == informational
    for page in (out / "index.html", out / "systems" / "struck_ball.html"):
        rows = re.findall(r'<tr class="informational">(.*?)</tr>', page.read_text(), re.S)
        assert len(rows) == 1 and "speed_ratio" in rows[0], page
    graded = len(validation.run.quantities) - 1
    assert f"{graded} of {graded} quantities pass (1 informational" in index.all_text
    document = json.loads((out / "results.json").read_text())
    flags = {q["name"]: q["graded"] for q in document["systems"][0]["quantities"]}
    assert flags["speed_ratio"] is False and sum(flags.values()) == graded


def test_every_string_is_escaped(validations, tmp_path):
    hostile = '<script>alert("x")</script> & <b>'
    run = validations[1].run
    quantities = [
        dataclasses.replace(q, reason=hostile, description=hostile) for q in run.quantities
    ]
    changed = compare.ValidationResult(
        dataclasses.replace(run, quantities=quantities), validations[1].convergence
    )
    out = write_report([changed], tmp_path / "r", wall_time=0.0)
    page_path = out / "systems" / f"{SYSTEMS[1]}.html"
    for path in (out / "index.html", page_path):
        raw = path.read_text()
        assert "<script>" not in raw and "<b>" not in raw
        page = Page(path)
        assert "script" not in page.tags and "b" not in page.tags
    assert hostile in Page(page_path).all_text


def _without_views(files: dict[str, bytes]) -> dict[str, bytes]:
    return {k: v for k, v in files.items() if not k.endswith("/view.html")}


def test_same_inputs_give_the_same_bytes(validations, tmp_path):
    first = write_report(validations, tmp_path / "a", wall_time=WALL)
    second = write_report(validations, tmp_path / "b", wall_time=WALL)
    assert _without_views(_files(first)) == _without_views(_files(second))
    assert len(_without_views(_files(first))) >= 10


def test_rerun_validations_differ_only_in_their_timings(registry, tmp_path):
    """Validating again gives the same report but for the measured wall times."""
    system = registry.get(SYSTEMS[1])
    first = write_report([compare.validate(system)], tmp_path / "a", wall_time=WALL)
    second = write_report([compare.validate(system)], tmp_path / "b", wall_time=WALL)
    timing = re.compile(rb"wall time [0-9.e+-]+ s")
    a, b = _without_views(_files(first)), _without_views(_files(second))
    assert a.keys() == b.keys()
    for name in a:
        assert timing.sub(b"", a[name]) == timing.sub(b"", b[name]), name


def test_the_embedded_view_is_deterministic_too(validations, tmp_path):
    if not _view_available():
        raise AssertionError("no view to compare")
    first = write_report(validations[1:], tmp_path / "a", wall_time=WALL)
    second = write_report(validations[1:], tmp_path / "b", wall_time=WALL)
    view = Path(f"systems/{SYSTEMS[1]}/view.html")
    assert (first / view).read_bytes() == (second / view).read_bytes()


# ---- atomic replacement ------------------------------------------------------------------


def test_an_interrupted_run_leaves_the_previous_report_intact(report, validations, tmp_path):
    target = tmp_path / "report"
    shutil.copytree(report, target)
    before = _files(target)
    calls = []

    def interrupt(message: str) -> None:
        calls.append(message)
        if len(calls) == 2:  # mid-way: the first system's page is written
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_report(validations, target, wall_time=9.0, progress=interrupt)
    assert len(calls) == 2
    assert _files(target) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # no temporary left


def test_a_finished_run_replaces_the_previous_report(report, validations, tmp_path):
    target = tmp_path / "report"
    shutil.copytree(report, target)
    messages = []
    write_report(validations[1:], target, wall_time=2.0, progress=messages.append)
    assert messages == [f"report: {SYSTEMS[1]}"]
    assert not (target / "systems" / f"{SYSTEMS[0]}.html").exists()
    assert json.loads((target / "results.json").read_text())["report"]["wall_time"] == 2.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_a_link_to_a_report_is_kept_and_its_report_replaced(report, validations, tmp_path):
    real = tmp_path / "real"
    shutil.copytree(report, real)
    link = tmp_path / "link"
    link.symlink_to(real, target_is_directory=True)
    write_report(validations[1:], link, wall_time=3.0)
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert json.loads((real / "results.json").read_text())["report"]["wall_time"] == 3.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]


def test_a_system_given_twice_is_refused(validations, tmp_path):
    with pytest.raises(InputError, match="given twice: simple_pendulum"):
        write_report(validations[:1] * 2, tmp_path / "r", wall_time=WALL)
    assert list(tmp_path.iterdir()) == []


def test_a_folder_that_is_not_a_report_is_refused(validations, tmp_path):
    target = tmp_path / "mine"
    target.mkdir()
    (target / "notes.txt").write_text("keep me")
    with pytest.raises(InputError, match="not a dynlab report"):
        write_report(validations, target, wall_time=WALL)
    assert (target / "notes.txt").read_text() == "keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


# ---- the 3-D view, present or not ----------------------------------------------------------


def _view_available() -> bool:
    try:
        from labs.view import static_html  # noqa: F401
    except ImportError:
        return False
    return True


def test_without_the_viewer_the_page_says_the_view_is_unavailable(
    validations, tmp_path, monkeypatch
):
    monkeypatch.setitem(sys.modules, "labs.view", None)  # import of labs.view fails
    out = write_report(validations[1:], tmp_path / "r", wall_time=WALL)
    page = Page(out / "systems" / f"{SYSTEMS[1]}.html")
    assert "The 3-D view is unavailable" in page.all_text
    assert "iframe" not in page.tags
    assert not (out / "systems" / SYSTEMS[1] / "view.html").exists()
    # and the index and results.json say so
    problems = json.loads((out / "results.json").read_text())["report"]["problems"]
    assert len(problems) == 1 and problems[0].startswith(f"{SYSTEMS[1]}: The 3-D view is")
    assert problems[0] in Page(out / "index.html").all_text


@pytest.mark.skipif(not _view_available(), reason="labs.view.static_html not there yet")
def test_with_the_viewer_the_page_embeds_the_self_contained_view(report):
    page = Page(report / "systems" / "simple_pendulum.html")
    assert "iframe" in page.tags and "simple_pendulum/view.html" in page.links
    view = (report / "systems" / "simple_pendulum" / "view.html").read_text()
    assert "<script" in view and "http://" not in view.split("<script")[0]


# ---- conserved quantities, derived from the model ----------------------------------------


def test_invariants_of_the_simple_pendulum_agree_with_its_own_energy_measure(validations):
    run = validations[0].run
    found = invariants(run.trajectories[0])
    assert [i.name for i in found.conserved] == ["energy"]
    assert any("gravity" in reason for reason in found.not_conserved)
    # the lab measures E from its bob sensor, m g z + m L^2 w^2 / 2, scaled by
    # m g L (1 - cos theta0); MuJoCo's E also holds the bob's 1e-12 kg m^2 inertia floor,
    # at most 1e-12 w_max^2 / 2 = 1e-12 g (1 - cos theta0) / L (J): the same drift in J
    p = run.parameters
    reach = p["mass"] * p["g"] * p["length"] * (1 - math.cos(p["amplitude"]))
    measured = next(q.simulated for q in run.quantities if q.name == "energy_drift") * reach
    energy = found.conserved[0]
    floor = 1e-12 * p["g"] * (1 - math.cos(p["amplitude"])) / p["length"]
    assert abs(energy.max_drift * energy.scale - measured) <= floor + 1e-14
    assert measured > 100 * floor  # the check resolves the drift itself
    # the scale, the largest sampled kinetic energy, is at most the exact one
    assert 0.999 * reach < energy.scale <= reach


def test_spherical_pendulum_conserves_angular_momentum_about_the_vertical(validations):
    found = invariants(validations[1].run.trajectories[0])
    names = [i.name for i in found.conserved]
    assert names == ["energy", "angular momentum z about (0, 0, 0) m"]
    momentum = found.conserved[1]
    assert momentum.scale > 0.1  # conical motion: L_z = m L^2 sin^2(alpha) Omega
    assert momentum.max_drift < 1e-9


def _trajectory(xml: str, qvel: list[float], nstep: int = 2000):
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qvel[:] = qvel
    mujoco.mj_forward(model, data)
    return simulate(model, state_of(model, data)[None], nstep)[0]


def test_a_free_body_without_gravity_conserves_every_component():
    xml = """<mujoco><option gravity="0 0 0" integrator="RK4" timestep="0.002"/>
      <worldbody><body pos="0.3 0 0"><freejoint/>
      <geom type="box" size="0.1 0.2 0.3" contype="0" conaffinity="0"/></body></worldbody>
      </mujoco>"""
    found = invariants(_trajectory(xml, [0.1, 0.0, 0.0, 3.0, 0.2, 0.1]))
    names = [i.name for i in found.conserved]
    assert names == ["energy"] + [f"angular momentum {a} about (0, 0, 0) m" for a in "xyz"]
    # RK4 at w h = 0.006 over 2000 steps: energy and momentum keep about 1e-10 or better
    assert max(i.max_drift for i in found.conserved) < 1e-8


def test_damping_and_contacts_are_not_counted_as_conserving():
    damped = """<mujoco><worldbody><body><joint type="hinge" axis="0 1 0" damping="0.1"/>
      <geom type="capsule" fromto="0 0 0 0 0 -1" size="0.02" contype="0" conaffinity="0"/>
      </body></worldbody></mujoco>"""
    found = invariants(_trajectory(damped, [1.0]))
    assert not found.conserved
    assert any("damping" in reason for reason in found.not_conserved)
    bouncing = """<mujoco><worldbody><geom type="plane" size="1 1 0.1"/>
      <body pos="0 0 0.2"><freejoint/><geom type="sphere" size="0.1"/></body>
      </worldbody></mujoco>"""
    found = invariants(_trajectory(bouncing, [0, 0, -1.0, 0, 0, 0], nstep=400))
    assert not found.conserved
    assert any("constraint" in reason for reason in found.not_conserved)


# ---- the tool ------------------------------------------------------------------------------


def test_the_cli_report_holds_the_same_document_as_validate_json(dynlab, tmp_path, report):
    out = tmp_path / "report"
    result = dynlab("validate", *SYSTEMS, "--json", "--report", str(out))
    assert result.code == 0, result.stderr
    stdout = result.json()
    written = json.loads((out / "results.json").read_text())
    assert written["systems"] == stdout["systems"] and written["passed"] == stdout["passed"]
    # stderr is not a terminal here: a line per system as it is validated (its page's
    # figures, sweep and view made with it); stdout stays the one JSON document above
    lines = result.stderr.strip().splitlines()
    assert len(lines) == len(SYSTEMS), result.stderr
    # the systems are validated in parallel: a line as each one finishes, counted in order
    names = []
    for k, line in enumerate(lines):
        found = re.fullmatch(rf"dynlab: \[{k + 1}/2\] validated (\w+): pass \([0-9.]+ s\)", line)
        assert found, line
        names.append(found[1])
    assert sorted(names) == sorted(SYSTEMS), lines
    # the parts made in the validation's workers (from their runs' trajectories) are the
    # files write_report makes from the same validations, byte for byte
    made = {k: v for k, v in _files(out / "systems").items() if k.endswith((".svg", "view.html"))}
    expected = {
        k: v for k, v in _files(report / "systems").items() if k.endswith((".svg", "view.html"))
    }
    assert sorted(made) == sorted(expected)
    assert [k for k in made if made[k] != expected[k]] == []


def test_the_index_run_time_is_the_printed_time_pages_included(dynlab, tmp_path):
    """The printed time covers the validation and the pages; the index's run time row and
    results.json (report.wall_time and report.pages_time) carry the same figures."""
    out = tmp_path / "report"
    result = dynlab("validate", SYSTEMS[0], "--report", str(out))
    assert result.code == 0, result.stderr
    # the summary is wrapped to 80 columns, its continuation lines indented two spaces
    summary = result.stdout.replace("\n  ", " ")
    printed = re.search(
        r", ([0-9.]+) s \(validation with the report's figures, sweeps and views ([0-9.]+) s, "
        r"pages ([0-9.]+) s\)",
        summary,
    )
    assert printed, result.stdout
    total, validation, pages_time = (float(v) for v in printed.groups())
    # each printed to 0.1 s: their sum within two roundings of the total
    assert abs(total - validation - pages_time) <= 0.1 + 1e-9
    row = {r[0]: r[1] for r in Page(out / "index.html").rows if len(r) == 2}["run time"]
    assert row == (
        f"{total:.1f} s (validation with the figures, sweeps and views {validation:.1f} s, "
        f"pages {pages_time:.1f} s)"
    )
    report = json.loads((out / "results.json").read_text())["report"]
    assert f"{report['wall_time']:.1f}" == f"{validation:.1f}"
    assert f"{report['pages_time']:.1f}" == f"{pages_time:.1f}"
    # the pages are timed, not left out (one system's pages can print as 0.0 s)
    assert report["pages_time"] > 0


# ---- a real browser ------------------------------------------------------------------------

CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api")
    if not Path("/usr/bin/chromium").exists():
        pytest.skip("no /usr/bin/chromium")
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
        yield browser
        browser.close()


def _open(browser, url: str):
    page = browser.new_page(viewport={"width": 1200, "height": 900})
    remote: list[str] = []

    def offline(route) -> None:  # the report must need no network: refuse and record
        if route.request.url.startswith(("file:", "data:", "blob:")):
            route.continue_()
        else:
            remote.append(route.request.url)
            route.abort()

    page.route("**/*", offline)
    page.goto(url)
    page.wait_for_load_state("load")
    return page, remote


def test_chromium_draws_the_index_and_a_system_page_offline(browser, report):
    page, remote = _open(browser, (report / "index.html").as_uri())
    assert page.title() == "dynlab validation report"
    assert page.locator("a[href='systems/simple_pendulum.html']").count() >= 3
    page.click("a[href='systems/simple_pendulum.html'] >> nth=0")
    page.wait_for_load_state("load")
    assert page.url.endswith("systems/simple_pendulum.html")
    sizes = page.eval_on_selector_all(
        "img", "els => els.map(e => [e.getAttribute('src'), e.complete, e.naturalWidth])"
    )
    assert len(sizes) >= 3
    for src, complete, width in sizes:
        assert complete and width > 0, src
    assert remote == []
    page.close()


@pytest.mark.skipif(not _view_available(), reason="labs.view.static_html not there yet")
def test_chromium_renders_the_embedded_3d_view(browser, report):
    page, remote = _open(browser, (report / "systems" / "simple_pendulum.html").as_uri())
    frame_element = page.wait_for_selector("iframe.view")
    frame = frame_element.content_frame()
    frame.wait_for_function(
        "() => window.viewer && document.querySelector('canvas')", timeout=30000
    )
    page.wait_for_timeout(1500)
    # a blank canvas is one colour: the rendered scene has many
    from io import BytesIO

    from matplotlib import image

    # the WebGL canvas alone (not the controls panel); the page is clipped to it because
    # the canvas, redrawn every frame, never counts as "stable" for an element screenshot
    frame_element.scroll_into_view_if_needed()
    box = frame.locator("canvas").first.bounding_box()
    png = page.screenshot(clip=box)
    rgb = image.imread(BytesIO(png), format="png")[..., :3].reshape(-1, 3)
    assert rgb.shape[0] > 10000
    # meshcat's background is a two-colour gradient (at most 256 steps): shaded bodies
    # add many more
    assert len(np.unique((rgb * 255).astype(np.uint8), axis=0)) > 256
    meshes = frame.evaluate("""() => { let n = 0;
        window.viewer.scene.traverse(o => { if (o.isMesh && o.visible) n += 1; });
        return n; }""")
    assert meshes >= 2
    assert remote == []
    page.close()


# ---- simulated against predicted over time ------------------------------------------------


def test_the_closed_form_qpos_becomes_a_time_history(report, validations, registry):
    """simple_pendulum declares analytic_qpos (the exact swing): the page plots the pivot's
    angle against it, and the two agree to the phase the period's tolerance allows."""
    page = Page(report / "systems" / "simple_pendulum.html")
    assert "simple_pendulum/history_1.svg" in page.links
    assert "joint pivot: simulated and predicted against time" in page.all_text
    from labs.report.writer import _time_history

    run = validations[0].run
    system = registry.get("simple_pendulum")
    p = system.params(run.parameters)
    curve = _time_history(system, run, p)["joint pivot"]
    trajectory = run.trajectories[0]
    assert np.array_equal(curve["simulated"], trajectory.qpos[:, 0])
    assert np.array_equal(curve["predicted"], system.analytic_qpos(p, trajectory.time)[:, 0])
    # a relative period error e shifts the swing by e t: |d theta| <= theta'_max e t_end,
    # theta'_max = sqrt(2 g (1 - cos theta0) / L); e the period's derived tolerance
    tolerance = next(q.tolerance for q in run.quantities if q.name == "period")
    rate = math.sqrt(2 * p.g * (1 - math.cos(p.amplitude)) / p.length)
    difference = np.max(np.abs(curve["simulated"] - curve["predicted"]))
    assert difference <= rate * tolerance * trajectory.time[-1]


def test_a_system_time_history_hook_is_plotted(registry, tmp_path):
    system = registry.get("free_vibration")
    validation = compare.validate(system)
    history = system.time_history(
        validation.run.trajectories, system.params(validation.run.parameters)
    )
    out = write_report([validation], tmp_path / "r", wall_time=0.1)
    page = Page(out / "systems" / "free_vibration.html")
    figures = [link for link in page.links if "/history_" in link]
    assert len(figures) == len(history) >= 1
    for label in history:
        assert f"{label}: simulated and predicted against time" in page.all_text


def test_a_spring_on_a_ball_joint_to_the_world_breaks_angular_momentum_only():
    """A torsional spring on every dof of a ball joint to the world: energy is kept (the
    spring is conservative), the vertical angular momentum is not (the world takes the
    spring's torque)."""
    xml = """<mujoco><option integrator="RK4" timestep="0.001"/><worldbody>
      <body pos="0 0 -1"><joint type="ball" pos="0 0 1" stiffness="0.5"/>
      <geom type="box" size="0.1 0.2 0.3" contype="0" conaffinity="0"/></body>
      </worldbody></mujoco>"""
    found = invariants(_trajectory(xml, [0.3, 0.2, 1.0]))
    assert [i.name for i in found.conserved] == ["energy"]
    assert any("joints to the world" in reason for reason in found.not_conserved)


def test_a_hinge_armature_counts_in_the_angular_momentum(registry):
    """spinning_hoop holds its spin with an armature (a rotor outside the bodies): MuJoCo's
    subtree momentum leaves it out, and without it L_z seemed to drift by 17 % in the
    third case as the bead climbed; with a qdot along the axis it is kept to roundoff."""
    run = compare.run(registry.get("spinning_hoop"))
    assert len(run.trajectories) >= 3
    for trajectory in run.trajectories:
        found = invariants(trajectory)
        momentum = [i for i in found.conserved if i.family.startswith("angular")]
        assert [i.name for i in momentum] == ["angular momentum z about (0, 0, 0) m"]
        assert momentum[0].max_drift < 1e-12


def test_a_force_from_outside_the_model_is_not_taken_for_conservation():
    """A central spring force installed as mjcb_passive for the run only (as a drag or
    orbit lab would): replaying recorded steps with the model alone disagrees, so the
    report claims nothing (it would otherwise draw the kinetic energy as a false drift)."""
    xml = """<mujoco><option gravity="0 0 0" integrator="RK4" timestep="0.002"/>
      <worldbody><body pos="0.3 0 0"><freejoint/>
      <geom type="sphere" size="0.05" contype="0" conaffinity="0"/></body></worldbody>
      </mujoco>"""

    def central(model, data):
        data.qfrc_passive[:3] += -4.0 * data.qpos[:3]

    plain = invariants(_trajectory(xml, [0, 0.5, 0, 0, 0, 0], nstep=500))
    assert [i.name for i in plain.conserved][0] == "energy"
    model = mujoco.MjModel.from_xml_string(xml)  # compiled before the callback is in
    data = mujoco.MjData(model)
    data.qvel[:] = [0, 0.5, 0, 0, 0, 0]
    mujoco.mj_forward(model, data)
    mujoco.set_mjcb_passive(central)
    try:
        trajectory = simulate(model, state_of(model, data)[None], 500)[0]
    finally:
        mujoco.set_mjcb_passive(None)
    found = invariants(trajectory)
    assert found.conserved == []
    assert "not reproduced by the model alone" in found.not_conserved[0]


def test_a_killed_runs_staging_folder_is_removed_by_the_next_run(validations, tmp_path):
    stale = tmp_path / ".report.abc123.partial"
    stale.mkdir()
    (stale / "index.html").write_text("half")
    write_report(validations[:1], tmp_path / "report", wall_time=WALL)
    assert not stale.exists()
    assert (tmp_path / "report" / "index.html").is_file()


# ---- one shared viewer script, typeset math, desktop and phone widths ----------------------

MATH_REASON = r"RK4's phase error $10 (\omega h)^4/120$ per period, $\frac{T - T_0}{T_0}$"


@pytest.fixture(scope="module")
def math_report(validations, tmp_path_factory) -> Path:
    """The report with a reason in the project's convention: TeX between $...$."""
    run = validations[0].run
    quantities = [dataclasses.replace(q, reason=MATH_REASON) for q in run.quantities]
    changed = compare.ValidationResult(
        dataclasses.replace(run, quantities=quantities), validations[0].convergence
    )
    return write_report(
        [changed, validations[1]], tmp_path_factory.mktemp("m") / "report", wall_time=WALL
    )


def test_the_views_share_one_copy_of_the_viewer_script(report):
    if not _view_available():
        raise AssertionError("no view to check")
    from labs.report.packed_script import payload
    from labs.view.page import viewer_script

    shared = report / "assets" / "meshcat-viewer.min.js"
    # packed: meshcat's very bytes, deflated behind the inflater, a third of their size
    assert payload(shared.read_text(encoding="utf-8")) == viewer_script()
    assert shared.stat().st_size < 0.4 * len(viewer_script())
    for name in SYSTEMS:
        view = (report / "systems" / name / "view.html").read_text()
        assert '<script src="../../assets/meshcat-viewer.min.js"></script>' in view
        # the scene only: without the script's 0.85 MB inlined
        assert len(view) < len(viewer_script()) / 4
        assert viewer_script()[:2000].decode() not in view


def test_a_view_carries_every_command_of_its_scene_deflated(report, validations, registry):
    """The view page inlines the scene as one zlib stream (length-prefixed msgpack
    commands): inflated, it is exactly the recorder's commands, uuids numbered as the
    standalone page numbers them; and it is a fraction of their base64."""
    import base64
    import struct
    import zlib

    from labs.report.writer import REPORT_KEYFRAMES, _keyframe_budget
    from labs.view import record
    from labs.view.page import numbered_uuids

    view = (report / "systems" / SYSTEMS[0] / "view.html").read_text()
    packed = re.search(r'var packed = "([A-Za-z0-9+/=]+)";', view).group(1)
    blob, messages, at = zlib.decompress(base64.b64decode(packed)), [], 0
    while at < len(blob):
        (size,) = struct.unpack_from("<I", blob, at)
        messages.append(blob[at + 4 : at + 4 + size])
        at += 4 + size
    with _keyframe_budget(REPORT_KEYFRAMES):
        recorder, _ = record(registry.get(SYSTEMS[0]), validations[0].run)
    expected = numbered_uuids(recorder.messages())
    assert messages == expected
    assert len(packed) < 0.5 * sum(len(base64.b64encode(m)) for m in expected)
    # the page's own script and style are the shared files, not inlined
    assert '<link rel="stylesheet" href="../../assets/dynlab-view.css">' in view
    assert "function fit()" not in view and "function fit()" in (
        report / "assets" / "dynlab-view.js"
    ).read_text(encoding="utf-8")


def test_math_in_a_reason_is_mathml_and_plain_text_is_kept(math_report):
    raw = (math_report / "systems" / f"{SYSTEMS[0]}.html").read_text()
    # HTML's parser puts <math> in the MathML namespace (checked in Chromium below)
    assert raw.count("<math>") >= 2
    assert "<mfrac>" in raw and "<mi>\u03c9</mi>" in raw  # the fraction, omega
    assert "$" not in raw.split("<body>")[1]
    assert "RK4&#x27;s phase error " in raw  # the text around it, escaped


def test_tex_that_does_not_convert_is_shown_as_written():
    from labs.report.pages import rich

    assert rich(r"a $\frac{1}{$ b") == r"a <code>\frac{1}{</code> b"
    assert rich("<b>$x^2$</b>").startswith("&lt;b&gt;<math")


VIEWPORTS = {"desktop": (1280, 800), "phone": (390, 844)}


@pytest.mark.parametrize("device", list(VIEWPORTS))
def test_chromium_index_and_system_page_fit_the_width_with_mathml(
    browser, math_report, device, tmp_path
):
    width, height = VIEWPORTS[device]
    for path in (math_report / "index.html", math_report / "systems" / f"{SYSTEMS[0]}.html"):
        page = browser.new_page(viewport={"width": width, "height": height})
        page.goto(path.as_uri())
        page.wait_for_load_state("load")
        assert page.locator("meta[name=viewport]").count() == 1
        # no horizontal overflow of the body: wide tables scroll inside their box
        overflow = page.evaluate("() => [document.documentElement.scrollWidth, window.innerWidth]")
        assert overflow[0] <= overflow[1], (path.name, overflow)
        boxes = page.eval_on_selector_all(
            "div.scroll", "els => els.map(e => e.getBoundingClientRect().right)"
        )
        assert boxes and max(boxes) <= width + 0.5
        if device == "desktop":  # at 1280 px no table needs its box's scroll bar
            over = page.eval_on_selector_all(
                "div.scroll",
                "els => els.map(e => e.querySelector('table').scrollWidth - e.clientWidth)",
            )
            assert max(over) <= 0, (path.name, over)
        if path.name != "index.html":
            # Chromium lays MathML out: a fraction's denominator sits under its
            # numerator (as unknown inline elements they would sit side by side)
            sizes = page.evaluate("""() => {
                const f = document.querySelector('mfrac');
                const [top, bottom] = [...f.children].map(c => c.getBoundingClientRect());
                return [f.namespaceURI, top.bottom, bottom.top, top.left, bottom.right]; }""")
            assert sizes[0] == "http://www.w3.org/1998/Math/MathML"
            assert sizes[2] >= sizes[1] - 1 and sizes[3] < sizes[4], sizes
            images = page.eval_on_selector_all(
                "figure img", "els => els.map(e => [e.complete, e.naturalWidth, e.width])"
            )
            figures = page.eval_on_selector_all(
                "figure", "els => els.map(e => e.getBoundingClientRect().right)"
            )
            assert all(c and n > 0 for c, n, _ in images) and max(figures) <= width + 0.5
            if device == "desktop":  # figures fill the column (but never overflow it)
                assert all(900 < w <= width for _, _, w in images)
            else:  # at the size they were drawn, their text legible, scrolled in their box
                assert all(w == n for _, n, w in images)
        page.screenshot(path=str(tmp_path / f"{device}-{path.stem}.png"), full_page=True)
        page.close()


@pytest.mark.skipif(not _view_available(), reason="labs.view.static_html not there yet")
def test_chromium_plays_the_view_from_the_shared_script_offline(browser, report):
    page, remote = _open(browser, (report / "systems" / f"{SYSTEMS[1]}.html").as_uri())
    scripts: list[str] = []
    page.on("request", lambda r: scripts.append(r.url) if r.url.endswith(".js") else None)
    page.reload()
    page.wait_for_load_state("load")
    frame = page.wait_for_selector("iframe.view").content_frame()
    frame.wait_for_function("() => window.viewer && window.dynlab_loaded", timeout=60000)
    # the shared copies only: meshcat's viewer, then the page's own script
    assert scripts == [
        (report / "assets" / "meshcat-viewer.min.js").as_uri(),
        (report / "assets" / "dynlab-view.js").as_uri(),
    ]
    # it plays: the caption's animation time advances (Chromium runs an iframe's
    # animation frames only while it is on screen)
    page.locator("iframe.view").scroll_into_view_if_needed()
    frame.wait_for_function(
        "() => parseFloat(document.getElementById('dynlab-time').textContent) > 0.05",
        timeout=60000,
    )
    assert remote == []
    page.close()


# ---- the book's chapters -------------------------------------------------------------------


def _document(name: str, section: str) -> dict:
    quantity = {
        "name": "q",
        "unit": "s",
        "predicted": 1.0,
        "simulated": 1.0,
        "error": 0.0,
        "error_kind": "relative",
        "tolerance": 1e-6,
        "passed": True,
        "graded": True,
    }
    convergence = {"quantity": "q", "observed_order": 4.0, "expected_order": 4.0, "passed": True}
    return {
        "system": name,
        "section": section,
        "passed": True,
        "quantities": [quantity],
        "convergence": convergence,
    }


def test_the_index_files_each_system_under_the_chapter_of_its_own_section():
    """One family spread over chapters (the particles: 2.3 and 4.x) appears in each, with
    the systems of that chapter only; chapters in the book's order, titled as the book."""
    from labs.report.pages import SystemEntry, chapter_of, index_page

    systems = [
        ("projectile", "4.2", "particles"),
        ("bead_on_rod", "2.3", "particles"),
        ("foucault", "2.3", "particles"),
        ("double_pendulum", "9.4", "pendulum"),
        ("simple_pendulum", "7.10", "pendulum"),
        ("gyrocompass_scaled", "1.8, 7.14", "gyrocompass"),
    ]
    documents = [_document(name, section) for name, section, _ in systems]
    entries = {
        name: SystemEntry(name, family, chapter_of(section)) for name, section, family in systems
    }
    html = index_page(documents, summary=[], passed=True, entries=entries)
    body = html.split('<h2 id="convergence">')[0]
    headings = re.findall(r'<h([23]) id="([^"]+)">([^<]+)</h\1>', body)
    assert [(level, title) for level, _, title in headings] == [
        ("2", "Chapter 1: Principles of dynamics and models"),
        ("3", "gyrocompass"),
        ("2", "Chapter 2: Kinematics of a particle"),
        ("3", "particles"),
        ("2", "Chapter 4: Dynamics of a particle: special problems"),
        ("3", "particles"),
        ("2", "Chapter 7: Dynamics of rigid bodies"),
        ("3", "pendulum"),
        ("2", "Chapter 9: Lagrange&#x27;s equations and the calculus of variations"),
        ("3", "pendulum"),
    ]
    ids = [anchor for _, anchor, _ in headings]
    assert len(set(ids)) == len(ids)  # every contents link has one target
    sections = body.split('<h3 id="')
    chapter2 = next(s for s in sections if s.startswith("chapter-2-particles"))
    assert "bead_on_rod" in chapter2 and "foucault" in chapter2 and "projectile" not in chapter2
    chapter4 = next(s for s in sections if s.startswith("chapter-4-particles"))
    assert "projectile" in chapter4 and "bead_on_rod" not in chapter4


def test_a_thinned_sweep_keeps_points_of_the_declared_grid_and_says_so(registry):
    """The report's cheaper sweeps (labs/report/sweeps.py) run on points of the system's
    declared grid, its ends and the named points among them, and their caption says how
    many of how many; a system not named runs its whole grid."""
    from labs.report.sweeps import STRIDES, report_sweep

    for name, (stride, kept, reason) in STRIDES.items():
        system = registry.get(name)
        parameter, start, stop, count = system.report_sweep
        grid = list(np.linspace(start, stop, int(count)))
        sweep = report_sweep(system)
        assert sweep.parameter == parameter and sweep.declared == count
        assert all(min(abs(v - g) for g in grid) < 1e-12 for v in sweep.values), name
        assert sweep.values[0] == grid[0] and sweep.values[-1] == grid[-1]
        assert all(any(abs(v - k) < 1e-9 for v in sweep.values) for k in kept), name
        assert set(grid[::stride]) <= set(sweep.values), name
        assert 8 <= sweep.points < count and list(sweep.values) == sorted(sweep.values)
        assert sweep.description().startswith(f"{sweep.points} of the declared {count} points")
        assert reason in sweep.description()
    whole = report_sweep(registry.get("simple_pendulum"))
    assert whole.points == whole.declared and whole.description() == f"{whole.points} points"


def test_the_sweep_point_at_the_validated_value_is_the_validated_run(registry):
    """A sweep whose grid holds the default reuses the validated run for that point
    (labs/report/writer.py _sweep): its row is the one a fresh run of that point gives,
    number for number; a run at another step (``validate --accuracy``) is not reused."""
    from labs.report import writer

    system = registry.get("unbalanced_rotor")  # 115 steps a run; its grid holds spin 100
    run = compare.validate(system).run
    assert writer._reusable(system, run)
    table, caption, _ = writer._sweep(system, run)
    (row,) = [r for r in table[1] if r[0] == run.parameters["spin"]]
    fresh = compare.run_many(system, [dict(run.parameters)])[0]
    from labs.report import pages

    expected = []
    for q in fresh.quantities:
        digits = pages.resolution(q.to_json())
        expected += [
            pages.esc(pages.fitted(q.predicted, digits)),
            pages.esc(pages.fitted(q.simulated, digits)),
        ]
        expected += [pages.esc(pages.brief(q.error)), pages.esc(pages.brief(q.tolerance))]
    assert [cell for cell, kind in row[1:] if kind == "num"] == expected
    for q, f in zip(run.quantities, fresh.quantities, strict=True):
        assert (q.predicted, q.simulated, q.error, q.tolerance) == (
            f.predicted,
            f.simulated,
            f.error,
            f.tolerance,
        )
    finer = compare.validate(system, accuracy=1e-9).run
    assert finer.timestep < run.timestep and not writer._reusable(system, finer)


# ---- the report's SVG plot writer ----------------------------------------------------------


def test_linear_ticks_are_nice_numbers_inside_the_padded_range():
    from labs.report.svgplot import linear_labels, linear_ticks

    low, high, ticks = linear_ticks(0.1, 72.26, 6)
    assert low < 0.1 and 72.26 < high < 75  # padded, not widened to the next tick (80)
    step = ticks[1] - ticks[0]
    assert step in (10.0, 20.0) and all(low <= t <= high for t in ticks)
    assert all(abs(t / step - round(t / step)) < 1e-9 for t in ticks)
    labels, factor = linear_labels(linear_ticks(-4e-9, 4e-9)[2])
    assert factor == "×10⁻⁹" and "0" in labels and "−4" in labels


def test_log_ticks_label_decades_and_their_1_2_5_inside_the_range():
    from labs.report.svgplot import log_ticks, power_of_ten

    low, high, ticks = log_ticks(2.5e-3, 2e-2, subdecades=True)
    assert low < 2.5e-3 and high > 2e-2
    # 0.1 decade of room each side: 2.5e-3 less 0.1 decade is 1.99e-3, so 2e-3 is in
    assert [power_of_ten(t) for t in ticks] == ["2×10⁻³", "5×10⁻³", "10⁻²", "2×10⁻²"]
    low, high, ticks = log_ticks(1e-12, 1e-2)  # ten decades: every second one
    assert len(ticks) <= 8 and all(low <= t <= high for t in ticks)


def test_a_simplified_line_stays_within_a_quarter_pixel_of_every_sample():
    from labs.report.svgplot import SIMPLIFY, _polyline

    x = np.linspace(0.0, 1000.0, 5000)
    y = 100 + 80 * np.sin(x / 37.0)
    path = _polyline(x, y)
    numbers = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", path.replace("M", " "))]
    points = np.cumsum(np.array(numbers).reshape(-1, 2), axis=0)  # first absolute, then steps
    assert len(points) < 600  # thinned from 5000
    # every sample lies within the tolerance (and the 0.05 px rounding of each end) of
    # the segment drawn across it, measured perpendicular to the segment
    k = np.clip(np.searchsorted(points[:, 0], x) - 1, 0, len(points) - 2)
    a, b = points[k], points[k + 1]
    d = b - a
    cross = (x - a[:, 0]) * d[:, 1] - (y - a[:, 1]) * d[:, 0]
    assert np.max(np.abs(cross) / np.hypot(d[:, 0], d[:, 1])) < SIMPLIFY + 0.1


def test_every_panel_labels_its_axes_and_a_broken_line_breaks(registry):
    from labs.report.svgplot import Panel, Series, figure

    svg = figure(
        [
            Panel(
                [Series([0, 1, 2, 3], [1.0, float("nan"), 2.0, 3.0], "#000", "a line")],
                "time (s)",
                "angle (rad)",
                title="a title",
            )
        ]
    )
    assert svg.startswith('<?xml version="1.0" encoding="utf-8"?>\n<svg ')
    for text in ("time (s)", "angle (rad)", "a title", "a line"):
        assert f">{text}</text>" in svg
    data = re.search(r'<path d="(M[^"]*)" stroke="#000"', svg).group(1)
    assert data.count("M") == 2  # the NaN parts the line in two runs


def test_a_coarser_sweep_passes_every_point_and_draws_the_curve_of_the_lab_s_own_step(registry):
    """A sweep in labs/report/sweeps.py's COARSER runs at the step for SWEEP_ACCURACY
    (the lab's own error model) and says so; at that step every point is within its
    tolerance, and the convergence quantity's simulated curve lies within 1e-3 of its
    panel's range of the one the lab's own step draws (the claim that a coarser step
    draws the same curve). Measured on the cheapest two of the list; the CI's report
    runs them all."""
    from labs.report import writer
    from labs.report.sweeps import COARSER, SWEEP_ACCURACY, report_sweep

    assert "bead_on_rod" not in COARSER  # its side force cannot be read at 1e-4
    for name in ("simple_pendulum", "heavy_top_nutation"):
        assert name in COARSER
        system = registry.get(name)
        sweep = report_sweep(system)
        assert sweep.accuracy == SWEEP_ACCURACY
        run = compare.validate(system).run
        table, caption, svg = writer._sweep(system, run)
        assert f"accuracy {SWEEP_ACCURACY:g}" in caption and svg
        points = len(sweep.values)
        assert caption.endswith(f"{points} of {points} within every tolerance"), caption
        quantity = system.convergence.quantity
        coarse, own = [], []
        for v in sweep.values:
            values = {**run.parameters, sweep.parameter: v}
            (fast,) = compare.run_many(system, [values], accuracy=SWEEP_ACCURACY)
            (fine,) = compare.run_many(system, [values])
            assert fast.timestep > 2 * fine.timestep and fast.passed, (name, v)
            coarse.append(next(q.simulated for q in fast.quantities if q.name == quantity))
            own.append(next(q.simulated for q in fine.quantities if q.name == quantity))
        span = max(own) - min(own)
        assert (
            span > 0 and max(abs(a - b) for a, b in zip(coarse, own, strict=True)) < 1e-3 * span
        ), name


def test_chromium_inflates_a_packed_script_to_its_very_text(browser):
    """labs/report/packed_script.py's inflater, in Chromium, on each kind of DEFLATE
    block: stored (zlib level 0), fixed Huffman (a short text at level 9) and dynamic
    Huffman with long repeats (a long text); and the packed viewer makes MeshCat."""
    from labs.report.packed_script import packed_script
    from labs.view.page import viewer_script

    words = " ".join(f"x{k * k % 997}é" for k in range(20000))  # UTF-8, repeats far back
    cases = [("short, fixed codes", "a = 1;", 9), ("stored", words[:70000], 0)]
    cases.append(("long, dynamic codes", words, 9))
    page = browser.new_page()
    page.set_content("<!DOCTYPE html><html><head></head><body></body></html>")
    for label, text, level in cases:
        source = f"window.inflated = {json.dumps(text)};".encode()
        page.add_script_tag(content=packed_script(source, level))
        assert page.evaluate("() => window.inflated") == text, label
    page.add_script_tag(content=packed_script(viewer_script()))
    assert page.evaluate("() => typeof MeshCat.Viewer") == "function"
    page.close()
