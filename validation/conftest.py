"""``pytest -m slow`` collects the slow checks that live beside the validation scripts
(``validation/**/*.py``, e.g. the per-gauge 3D-against-1D convergence); the default run,
``-m 'not slow'``, does not import them at all."""
import pytest


def _slow_selected(config):
    expression = config.option.markexpr or ""
    return "slow" in expression and "not slow" not in expression


def pytest_collect_file(file_path, parent):
    if (file_path.suffix == ".py" and file_path.name != "conftest.py"
            and _slow_selected(parent.config)):
        return pytest.Module.from_parent(parent, path=file_path)
    return None
