"""The Python examples of the README run as written: every ```python block of README.md is
executed in a fresh namespace (their asserts are part of the documentation's promise)."""

import re

import pytest

from conftest import REPO_ROOT

README = REPO_ROOT / "README.md"


def _blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def test_the_readme_has_python_examples():
    assert len(_blocks()) >= 2


@pytest.mark.parametrize("index", range(len(_blocks())))
def test_readme_python_block_runs(index, capsys):
    code = _blocks()[index]
    exec(compile(code, f"README.md python block {index}", "exec"), {"__name__": "readme"})
