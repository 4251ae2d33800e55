"""The README's Python examples run as written.

From the source tree the README is read beside ``tests/``; against an installed wheel (the wheel
test copies ``tests/`` elsewhere) it is the package's long description, the same text.
"""

import importlib.metadata
import importlib.util
import pathlib
import re

import pytest

README = pathlib.Path(__file__).parent.parent / "README.md"
TEXT = README.read_text() if README.exists() else importlib.metadata.metadata("ballplate").get_payload()
BLOCKS = re.findall(r"```python\n(.*?)```", TEXT, flags=re.S)


def test_readme_has_python_examples():
    assert BLOCKS


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs(index, tmp_path, monkeypatch):
    if "ballplate.dask" in BLOCKS[index] and importlib.util.find_spec("zarr") is None:
        pytest.skip("the dask extra needs Python >= 3.11 (zarr 3)")
    monkeypatch.chdir(tmp_path)
    exec(compile(BLOCKS[index], f"README.md block {index}", "exec"), {})
