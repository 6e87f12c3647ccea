"""Runs the Python blocks of the README's "From Python" section, in order, in one namespace,
so that the examples users copy are the ones CI ran.

Usage: python readme_python.py README.md RECORDING.mcap
(RECORDING is placed at out/braked_slope.mcap of a scratch directory the blocks run in.)
"""
import os
import pathlib
import re
import shutil
import sys
import tempfile


def blocks(readme: str) -> list[str]:
    section = readme.split("\n## From Python\n", 1)[1].split("\n## ", 1)[0]
    found = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(found) >= 2, f"expected the model and the recording examples, found {len(found)} blocks"
    return found


def main(readme_path: str, recording: str) -> None:
    code = blocks(pathlib.Path(readme_path).read_text())
    with tempfile.TemporaryDirectory() as scratch:
        os.makedirs(os.path.join(scratch, "out"))
        shutil.copy(recording, os.path.join(scratch, "out", "braked_slope.mcap"))
        os.chdir(scratch)
        namespace: dict = {"__name__": "__readme__"}
        for i, block in enumerate(code):
            exec(compile(block, f"README python block {i + 1}", "exec"), namespace)
    print(f"README: {len(code)} Python blocks ran")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
