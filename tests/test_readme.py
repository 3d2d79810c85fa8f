"""The README's examples run as written, so the first thing a reader tries works."""

import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


def test_readme_opens_with_demo_and_test_commands():
    first = _blocks("sh")[0].splitlines()
    assert first[0].startswith("make demo")
    assert first[1].startswith("make test")
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    assert "make test" in ci


def test_readme_python_examples_run(tmp_path):
    blocks = _blocks("python")
    assert blocks, "the README has Python examples"
    for code in blocks:
        subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True, timeout=300)
