import importlib
import importlib.util
import json
import os
import pathlib
import pkgutil
import sys

# Outputs above 2 GiB are refused (MemoryError) while the suite runs: its fuzzers ask for sizes that
# fit in this machine's memory but not beside the other suites and builds sharing it.
os.environ.setdefault("BALLPLATE_MAX_BYTES", str(2 << 30))

import pytest

import ballplate

sys.path.insert(0, str(pathlib.Path(__file__).parent))


def package_modules() -> list[str]:
    """Every module of the package (the extension's too), by name."""
    return [m.name for m in pkgutil.walk_packages(ballplate.__path__, "ballplate.")]


# Hypothesis draws, now and then, constants it finds in the source of the code under test, the
# modules loaded when it draws: which of the package's are loaded would make the derandomized
# examples depend on which tests ran before (a single file draws other examples than the whole
# suite). Every module is loaded up front so that any run draws the same; an extra that is not
# installed leaves its module out on every run alike.
for name in package_modules():
    try:
        importlib.import_module(name)
    except ImportError:
        pass

# The dask extra needs zarr 3, which needs Python >= 3.11: without it there are no Dask tests.
collect_ignore = [] if importlib.util.find_spec("zarr") else ["test_dask.py"]


def pytest_report_header(config):
    """Where the package under test lives: the source tree, or a venv's site-packages (scripts/wheel-test)."""
    return f"ballplate: {ballplate.__file__}"


@pytest.fixture(scope="session")
def reference():
    """The paper's example solved to 12 digits (a copy of shared/reference-values.json)."""
    return json.loads((pathlib.Path(__file__).parent / "data" / "reference-values.json").read_text())
