"""Render a Drake diagram to SVG with Graphviz ``dot`` (Debian package ``graphviz``)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path


def render_svg(diagram, path: str | Path, max_depth: int = 1) -> Path:
    """Write ``path`` (.svg) from ``diagram.GetGraphvizString``; the .dot source beside it.

    Parameters
    ----------
    diagram : pydrake Diagram
        What to draw.
    path : str or Path
        The SVG file to write (its folder is created); the ``.dot`` file goes beside it.
    max_depth : int
        How many levels of nested diagrams to expand.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    RuntimeError
        Graphviz ``dot`` is not installed, or it failed (its message included).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    dot_source = diagram.GetGraphvizString(max_depth=max_depth)
    dot_path = path.with_suffix(".dot")
    dot_path.write_text(dot_source)
    exe = shutil.which("dot")
    if exe is None:
        raise RuntimeError("render_svg: Graphviz 'dot' not found; install it (Debian: apt-get install graphviz)")
    result = subprocess.run([exe, "-Tsvg", str(dot_path), "-o", str(path)], capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"render_svg: dot failed on {dot_path}: {result.stderr.strip()}")
    return path


def render_all(diagrams_by_file: dict, out_dir: str | Path) -> list[Path]:
    """Render ``{file name: diagram}`` into ``out_dir``; return the SVG paths.

    What the ``render_<name>.py`` scripts in the repository's ``diagrams/`` folder call
    (they print the paths).

    Parameters
    ----------
    diagrams_by_file : dict
        ``{"name.svg": diagram}``.
    out_dir : str or Path
        The folder to write into.

    Returns
    -------
    list of Path
        The SVG files, in the order given.
    """
    return [render_svg(diagram, Path(out_dir) / name) for name, diagram in diagrams_by_file.items()]
