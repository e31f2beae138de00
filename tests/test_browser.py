"""Meshcat pages in headless Chromium (Debian's ``chromium`` and ``chromium-driver``, through
selenium): a recording loads without console errors and holds the robot and the overlay; on a live
session's page, clicking Push pushes the robot.

Set ``DCM_DRAKE_SCREENSHOT=docs/live_session.png`` to save the live page as the README's screenshot.
"""

import os
import shutil
import signal
import time

import pytest
from conftest import cli_process, needs_robot_data

CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")
try:
    from selenium import webdriver
except ImportError:
    webdriver = None
MISSING = ("selenium is not installed (pip install -e '.[browser]')" if webdriver is None else
           "needs Debian's chromium and chromium-driver (.ci/run installs them)" if not (CHROMIUM and CHROMEDRIVER) else "")
if MISSING and os.environ.get("DCM_DRAKE_REQUIRE_BROWSER"):  # CI: never skip silently
    raise RuntimeError(f"DCM_DRAKE_REQUIRE_BROWSER is set but the browser tests cannot run: {MISSING}")
pytestmark = pytest.mark.skipif(bool(MISSING), reason=MISSING)

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1000,640")
#: Scene paths the page must hold: the robot, and each kind of overlay object.
SCENE = ("drake/visualizer/humanoid/pelvis", "drake/dcm_drake/dcm", "drake/dcm_drake/vrp_cmd", "drake/dcm_drake/com",
         "drake/dcm_drake/trails/dcm/0", "drake/dcm_drake/footsteps/3", "drake/dcm_drake/plan/3",
         "drake/dcm_drake/push_0/head", "drake/dcm_drake/push_0/shaft")
CLICK = """
for (const e of document.querySelectorAll('.dg li.cr.function')) {
    if (e.querySelector('.property-name').textContent === arguments[0]) { e.click(); }
}"""
VISIBLE = """
let node = viewer.scene_tree;
for (const name of arguments[0].split('/')) { node = node && node.children[name]; }
return Boolean(node && node.object.visible);
"""
HAS_PATH = """
let node = viewer.scene_tree;
for (const name of arguments[0].split('/')) { node = node && node.children[name]; }
return Boolean(node);
"""


@pytest.fixture
def browser(tmp_path):
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (*FLAGS, f"--user-data-dir={tmp_path / 'chromium'}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


def wait_for(predicate, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.2)
    return False


def scene_paths_missing(driver):
    if not driver.execute_script("return typeof viewer !== 'undefined'"):
        return list(SCENE)
    return [path for path in SCENE if not driver.execute_script(HAS_PATH, path)]


def console_errors(driver):
    return [entry for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]


def test_recording_loads_without_errors_and_holds_robot_and_overlay(tmp_path, browser):
    from dcm_drake.cli import main

    scenario = tmp_path / "pushed_walk.yaml"  # walking with step adjustment, pushed after 1 s
    scenario.write_text("name: pushed_walk\nstep_adjustment: true\nwalking: {n_steps: 6}\n"
                        "pushes:\n  - {body: pelvis, start_s: 1.0, duration_s: 0.1, force_N: [0.0, 150.0, 0.0]}\n")
    record = tmp_path / "run.html"
    assert main(["run", str(scenario), "--duration", "1.5", "--record", str(record)]) == 0
    browser.get(record.as_uri())
    assert wait_for(lambda: not scene_paths_missing(browser)), scene_paths_missing(browser)
    legend = browser.execute_script("const e = document.getElementById('dcm-drake-legend'); return e && e.innerText")
    assert legend and "DCM, measured" in legend and "nominal plan" in legend
    time.sleep(1.0)  # let the animation play a little
    assert console_errors(browser) == []


def test_live_page_push_button_pushes_the_robot(browser):
    with cli_process("run", "walk_push_lateral", "--meshcat") as process:
        first = next(line for line in process.stdout if line.startswith("live session"))
        browser.get(first.split(" at ")[-1].strip())
        assert wait_for(lambda: not scene_paths_missing(browser)), scene_paths_missing(browser)
        names = "return Array.from(document.querySelectorAll('.dg li.cr .property-name')).map(e => e.textContent)"
        assert wait_for(lambda: "Push" in browser.execute_script(names))
        labels = browser.execute_script(names)
        assert {"Pause / Resume", "Restart", "push impulse [N s]", "sustained force [N]"} <= set(labels)
        output = []

        def click_and_wait(button, said):
            browser.execute_script(CLICK, button)
            assert wait_for(lambda: output.append(process.stdout.readline()) or said in output[-1], 60), output

        browser.execute_script(CLICK, "Push")
        assert wait_for(lambda: browser.execute_script(VISIBLE, "drake/dcm_drake/push_1"), 30)  # the live push's arrow
        assert wait_for(lambda: output.append(process.stdout.readline()) or "push 20 N s" in output[-1], 60), output
        click_and_wait("Pause / Resume", "paused at")
        screenshot = os.environ.get("DCM_DRAKE_SCREENSHOT")
        if screenshot:
            browser.execute_script("const b = document.querySelector('.dg .close-button'); "
                                   "if (b && b.textContent.includes('Open')) b.click();")
            time.sleep(1.0)  # rendered
            browser.save_screenshot(screenshot)
        assert console_errors(browser) == []
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=60) == 0


MESH_VERTICES = """
let node = viewer.scene_tree;
for (const name of arguments[0].split('/')) { node = node && node.children[name]; }
if (!node) { return -1; }
let count = 0;
node.object.traverse(o => { if (o.isMesh && o.geometry && o.geometry.attributes.position) {
    count += o.geometry.attributes.position.count; } });
return count;
"""


@pytest.mark.parametrize("robot, body", [
    pytest.param("talos", "talos/leg_left_4_link", marks=needs_robot_data()),
    pytest.param("g1", "g1_29dof_rev_1_0/left_knee_link", marks=needs_robot_data()),
])
def test_recording_shows_the_robots_own_meshes(tmp_path, browser, robot, body):
    """Talos's and G1's visual meshes (.stl upstream, converted to .obj) are in the recording."""
    from dcm_drake.cli import main

    record = tmp_path / f"{robot}.html"
    assert main(["run", "stand", "--robot", robot, "--duration", "0.2", "--record", str(record)]) == 0
    browser.get(record.as_uri())
    path = f"drake/visualizer/{body}"
    assert wait_for(lambda: browser.execute_script("return typeof viewer !== 'undefined'")
                    and browser.execute_script(MESH_VERTICES, path) > 100), browser.execute_script(MESH_VERTICES, path)
    assert console_errors(browser) == []
