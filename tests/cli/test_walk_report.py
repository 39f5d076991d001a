"""``biped walk``'s report folder: summary.json is the --json text, summary.md and index.html
lead with the verdict, name the command and the changed parameters, and every file they
name is there; index.html renders in a real browser (Chromium, when installed)."""

from __future__ import annotations

import contextlib
import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

from biped.cli.app import main
from biped.params import ParameterSet

pytestmark = pytest.mark.slow

# Short walks, one of each experiment; the hung one with a gain override.
WALKS = {
    "spatial10": ["--gait", "brisk", "--steps", "2"],
    "planar6_free": ["--robot", "planar6", "--steps", "3"],
    "planar6_hung": ["--robot", "planar6", "--hung", "--controller", "pid_II", "--steps", "3"],
}


def _walk(argv: list[str]) -> tuple[int, str]:
    """Run ``biped walk ARGV`` in this process; its status and stdout."""
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        status = main(["walk", *argv])
    return status, buffer.getvalue()


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, str, list[str]]]:
    """Each walk of WALKS: its folder, its stdout and its arguments."""
    root = tmp_path_factory.mktemp("walks")
    overrides = root / "gains.toml"
    overrides.write_text("[gains_pid_II]\nkp1 = 25\n", encoding="utf-8")
    done = {}
    for name, args in WALKS.items():
        out = root / name
        extra = ["--params", str(overrides)] if name == "planar6_hung" else []
        argv = [*args, *extra, "--no-video", "--json", "--out", str(out)]
        status, stdout = _walk(argv)
        assert status == 0, (name, stdout)
        done[name] = (out, stdout, argv)
    return done


@pytest.mark.parametrize("name", sorted(WALKS))
def test_stdout_json_is_summary_json_byte_for_byte(
    runs: dict[str, tuple[Path, str, list[str]]], name: str
) -> None:
    out, stdout, argv = runs[name]
    assert stdout == (out / "summary.json").read_text(encoding="utf-8")
    data = json.loads(stdout)
    assert data["report"] == str(out)
    # The command as given, options in the order of biped walk's options.
    assert data["command"].startswith("biped walk ")
    assert set(data["command"].split()[2:]) == set(argv)
    assert set(data["versions"]) == {"biped", "Python", "MuJoCo", "NumPy"}
    assert data["wall_total_s"] > 0.0 and data["verdict"]["status"] == "ok"


def test_the_command_keeps_the_order_of_the_options(
    runs: dict[str, tuple[Path, str, list[str]]],
) -> None:
    out, stdout, _ = runs["planar6_free"]
    assert json.loads(stdout)["command"] == (
        f"biped walk --robot planar6 --steps 3 --out {out} --no-video --json"
    )


@pytest.mark.parametrize("name", sorted(WALKS))
def test_summary_md_leads_with_the_verdict_and_the_command(
    runs: dict[str, tuple[Path, str, list[str]]], name: str
) -> None:
    out, stdout, _ = runs[name]
    lines = (out / "summary.md").read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("# ")
    expected = (
        "**Verdict: ok** — did not fall, tracked its plan."
        if name == "planar6_hung"
        else "**Verdict: ok** — did not fall, stable, tracked its plan."
    )
    assert lines[2] == expected
    assert lines[4].startswith(f"Made by `{json.loads(stdout)['command']}` on ")
    assert lines[6].startswith("Versions: biped ")
    text = "\n".join(lines)
    for literal in ("None", "True", "False", "real-time factor", "(0.0 %)"):
        assert literal not in text


@pytest.mark.parametrize("name", sorted(WALKS))
def test_every_file_the_pages_name_is_in_the_folder(
    runs: dict[str, tuple[Path, str, list[str]]], name: str
) -> None:
    out, _, _ = runs[name]
    markdown = (out / "summary.md").read_text(encoding="utf-8")
    page = (out / "index.html").read_text(encoding="utf-8")
    images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", markdown)
    assert images == re.findall(r'<img src="([^"]+)"', page)
    linked = re.findall(r"(?<!!)\[[^]]*\]\(([^)]+)\)", markdown)
    assert linked == re.findall(r'<a href="([^"]+)"', page)
    assert {"log.csv" if name != "planar6_hung" else "errors.csv", "parameters.json"} <= set(linked)
    for file in images + linked:
        assert (out / file).is_file(), file
    every_png = sorted(p.name for p in out.glob("*.png"))
    assert sorted(images) == every_png  # every plot is shown
    if name != "planar6_hung":
        assert {"tracking_error.png", "support.png", "zmp.png", "margin.png"} <= set(images)


def test_a_changed_parameter_is_shown_with_its_old_and_new_value(
    runs: dict[str, tuple[Path, str, list[str]]],
) -> None:
    out, _, argv = runs["planar6_hung"]
    source = argv[argv.index("--params") + 1]
    old = ParameterSet.shipped("planar6.toml").sections["gains_pid_II"]["kp1"]
    text = (out / "summary.md").read_text(encoding="utf-8")
    assert "Parameters: `planar6.toml` with 1 entry changed from the shipped defaults:" in text
    row = f"| gains_pid_II.kp1 | {old.value_as_written:g} {old.unit} | 25 {old.unit} | {source} |"
    assert row in text
    page = (out / "index.html").read_text(encoding="utf-8")
    assert f"<td>{old.value_as_written:g} {old.unit}</td><td>25 {old.unit}</td>" in page


def test_a_fall_prints_its_summary_json(tmp_path: Path) -> None:
    out = tmp_path / "fall"
    args = ["--gait", "brisk", "--steps", "6", "--preview", "0", "--force", "--no-video"]
    status, stdout = _walk([*args, "--json", "--out", str(out)])
    assert status == 4
    assert stdout == (out / "summary.json").read_text(encoding="utf-8")
    data = json.loads(stdout)
    assert data["fell"] is True and data["verdict"]["status"] == "fell"
    assert data["error"].startswith("spatial10 fell at t = ")
    assert data["fall_time_s"] > 0.0 and data["steps_completed"] < 6
    verdict = (out / "summary.md").read_text(encoding="utf-8").splitlines()[2]
    assert verdict.startswith(f"**Verdict: fell** — it fell at t = {data['fall_time_s']:.2f} s (")
    # Every robot's result names the step under way at the fall and the foot it moves.
    assert data["fall_step"] == data["steps_completed"] + 1 and data["fall_foot"] in (
        "right",
        "left",
    )
    assert verdict.endswith(
        f"after {data['steps_completed']} of 6 steps, in step {data['fall_step']}, which moves "
        f"the {data['fall_foot']} foot."
    )


# Sets on <body>, once the page has loaded, how many images it has and which did not load.
_IMAGE_CHECK = """<script>window.addEventListener("load", () => {
  const images = [...document.images];
  document.body.setAttribute("data-images", String(images.length));
  document.body.setAttribute("data-broken", images
    .filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute("src")).join(" "));
});</script>"""


def _chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        pytest.skip("chromium is not on PATH (CI installs it: .ci/run)")
    return found


def _loaded(browser: str, page: Path) -> tuple[int, list[str]]:
    """How many images ``page`` has and those that did not load, in headless Chromium."""
    check = page.with_name("check.html")
    check.write_text(
        page.read_text(encoding="utf-8").replace("</body>", _IMAGE_CHECK + "</body>"),
        encoding="utf-8",
    )
    command = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--dump-dom"]
    dom = subprocess.run(
        [*command, check.as_uri()], capture_output=True, text=True, timeout=120, check=True
    ).stdout
    check.unlink()
    body = re.search(r'<body data-images="(\d+)" data-broken="([^"]*)"', dom)
    assert body is not None, dom[:500]
    return int(body.group(1)), body.group(2).split()


def test_index_html_renders_in_chromium_with_every_image(
    runs: dict[str, tuple[Path, str, list[str]]], tmp_path: Path
) -> None:
    from PIL import Image

    browser = _chromium()
    out, _, _ = runs["planar6_free"]
    page = out / "index.html"
    count, broken = _loaded(browser, page)
    assert count == len(list(out.glob("*.png"))) and broken == []
    # The check fails where it should: a page whose image is missing.
    bad = tmp_path / "bad" / "index.html"
    bad.parent.mkdir()
    bad.write_text(page.read_text(encoding="utf-8"), encoding="utf-8")
    assert _loaded(browser, bad) == (count, re.findall(r'<img src="([^"]+)"', page.read_text()))
    # The screenshot shows a page: mostly white, with text and plots on it.
    shot = tmp_path / "page.png"
    subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
         f"--screenshot={shot}", "--window-size=1200,1600", page.as_uri()],
        capture_output=True, timeout=120, check=True,
    )  # fmt: skip
    with Image.open(shot) as image:
        grey = image.convert("L")
        assert grey.size == (1200, 1600)
        histogram = grey.histogram()
    dark = sum(histogram[:128]) / (1200 * 1600)
    assert 0.01 < dark < 0.5  # text and lines, not a blank or black page
