"""Execute notebooks in place so they are committed with their outputs.

    python notebooks/execute_notebooks.py [NOTEBOOK ...]      (default: all in notebooks/)
"""

import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent


def execute(path, timeout_s=900):
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=timeout_s, kernel_name="python3", resources={"metadata": {"path": str(HERE)}}).execute()
    return nb


def main(paths):
    for p in paths or sorted(HERE.glob("*.ipynb")):
        nb = execute(p)
        nbformat.write(nb, p)
        print("executed", p)


if __name__ == "__main__":
    main([Path(p) for p in sys.argv[1:]])
