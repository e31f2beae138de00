"""Where the package finds its data files and puts its caches (dcm_drake/resources.py), and --version.

The installed wheel itself is checked by .ci/smoke_wheel.sh, from outside the repository."""

import importlib.metadata
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from dcm_drake import __version__, resources
from dcm_drake.cli import main

REPO = Path(__file__).resolve().parents[1]  # the checkout the tests run from (tests/ is not installed)


def test_model_is_found_in_the_models_package():
    spec = importlib.util.find_spec(resources.MODELS_PACKAGE)
    assert spec is not None, "dcm_drake.models is not importable: is the package installed?"
    (models_dir,) = spec.submodule_search_locations
    path = resources.model_path()
    assert path == Path(models_dir) / "humanoid.urdf"
    assert path.is_file() and "<robot name=" in path.read_text()


def test_robot_parses_the_model_the_helper_finds():
    from dcm_drake.robots import load_robot_description
    from dcm_drake.robots.model import model_path

    assert model_path(load_robot_description("humanoid")) == resources.model_path("humanoid.urdf")


def test_missing_data_file_names_the_file_and_what_there_is():
    with pytest.raises(FileNotFoundError, match=r"'no_such\.urdf' not found in dcm_drake\.models.*humanoid\.urdf"):
        resources.model_path("no_such.urdf")


def test_missing_data_package_says_the_install_is_incomplete():
    with pytest.raises(ModuleNotFoundError, match="dcm_drake.no_such is missing from the installed dcm_drake"):
        resources.data_dir("dcm_drake.no_such")


def test_plain_checkout_finds_the_top_level_models_folder():
    # Without the editable install's import hook, dcm_drake.models does not exist in a checkout.
    code = (
        "import sys; sys.meta_path = [f for f in sys.meta_path if 'editable' not in getattr(f, '__module__', '')];"
        "import importlib.util; assert importlib.util.find_spec('dcm_drake.models') is None;"
        "from dcm_drake.resources import model_path; print(model_path())"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True).stdout
    assert Path(out.strip()) == REPO / "models" / "humanoid.urdf"


@pytest.fixture
def no_cache_env(monkeypatch):
    monkeypatch.delenv(resources.CACHE_DIR_ENV, raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    return monkeypatch


def test_cache_dir_env_var_comes_first(no_cache_env, tmp_path):
    no_cache_env.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    no_cache_env.setenv(resources.CACHE_DIR_ENV, str(tmp_path / "mine"))
    assert resources.cache_dir() == tmp_path / "mine"
    assert (tmp_path / "mine").is_dir() and not (tmp_path / "xdg").exists()


def test_cache_dir_then_xdg_cache_home(no_cache_env, tmp_path):
    no_cache_env.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert resources.cache_dir() == tmp_path / "dcm_drake"
    assert (tmp_path / "dcm_drake").is_dir()


def test_cache_dir_then_home_cache(no_cache_env, tmp_path):
    no_cache_env.setenv("HOME", str(tmp_path))
    no_cache_env.setenv("XDG_CACHE_HOME", "relative/ignored")  # the XDG spec: relative paths are ignored
    assert resources.cache_dir() == tmp_path / ".cache" / "dcm_drake"


def test_relative_cache_dir_env_var_is_refused(no_cache_env, tmp_path):
    no_cache_env.chdir(tmp_path)
    no_cache_env.setenv(resources.CACHE_DIR_ENV, "cache")
    with pytest.raises(ValueError, match="DCM_DRAKE_CACHE_DIR must be an absolute path, got 'cache'"):
        resources.cache_dir()
    assert not (tmp_path / "cache").exists()


def test_version_flag_prints_the_installed_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.split() == ["python", "-m", "dcm_drake", __version__]
    # pyproject.toml reads the version from dcm_drake/_version.py: the installed metadata agrees.
    assert importlib.metadata.version("dcm_drake") == __version__
