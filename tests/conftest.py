import json
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))


@pytest.fixture(scope="session")
def reference():
    """The paper's example solved to 12 digits (a copy of shared/reference-values.json)."""
    return json.loads((pathlib.Path(__file__).parent / "data" / "reference-values.json").read_text())
