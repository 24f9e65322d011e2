"""Output safety for the command-line programs: probe every output location before any
computation, never touch an input, and write a command's outputs as one unit.

Guarantees (tested in ``tests/test_reliability_outputs.py``):

* **Probed first.** :func:`probe_output_file` / :func:`probe_output_dir` refuse, with an
  :class:`~qzs_drake.errors.InputError` that names the flag and the path, an output whose
  parent folder is missing or is a file, a file path that is a folder, an unwritable
  place, an unknown plot extension, and an output that is one of the inputs.
* **Input never touched.** :func:`check_no_overlap` refuses an output folder that is, holds
  or sits inside an input folder; :func:`probe_output_file` refuses an output file that is
  an input file.
* **One unit.** :class:`OutputTransaction` writes every file to a hidden temporary name
  beside its final name; only when the command has produced all of them are they renamed
  into place.  On any error (or Ctrl-C) the temporaries are removed and no final file is
  created or changed.
* **Folders replaced only when they are ours.** :func:`replace_folder` writes a whole folder
  (e.g. a calibration's OUT_DIR) in a temporary sibling and swaps it in; an existing folder
  is replaced only if every file in it is one that the same command wrote (listed in its
  ``.qzs-output.json`` manifest; for an older output without a manifest, a ``report.json``
  of the command's format and only files of the kinds that command writes).  Any other
  file in it (user data, a measurement) makes it refuse, naming the file.
* **Normal permissions.** Files and folders get the usual mode under the process umask
  (e.g. 0644 / 0755), not the 0600 / 0700 of ``tempfile``.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

from qzs_drake.errors import InputError

MANIFEST = ".qzs-output.json"
MANIFEST_FORMAT = "qzs-output/1"


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def normal_mode(is_dir: bool) -> int:
    """0777 (folders) or 0666 (files) under the process umask."""
    return (0o777 if is_dir else 0o666) & ~_umask()


def plot_formats() -> set:
    """File extensions matplotlib can save (``png``, ``pdf``, ``svg`` ...), without pyplot."""
    from matplotlib.figure import Figure

    return set(Figure().canvas.get_supported_filetypes())


def _name(flag: str | None, path) -> str:
    return f"{flag} {path}" if flag else str(path)


def _check_parent(path: Path, flag: str | None) -> Path:
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise InputError(f"{_name(flag, path)}: the folder {parent} does not exist (create it first)")
    if not parent.is_dir():
        raise InputError(f"{_name(flag, path)}: {parent} is a file, not a folder")
    check_writable(parent, f"{_name(flag, path)}: cannot write in {parent}")
    return parent


def check_writable(folder: Path, message: str, hint: str = "") -> None:
    """Refuse a folder a file cannot be created in, before any work: ``InputError`` of
    ``"<message> (<the OS's reason>) <hint>"``.  The probe file is removed."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".qzs-probe-", dir=folder)
    except OSError as exc:
        raise InputError(f"{message} ({exc.strerror or exc})" + (f" {hint}" if hint else "")) from None
    os.close(fd)
    os.unlink(probe)


def _same(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve()
    except OSError:
        return False


def probe_output_file(path, flag: str | None = None, *, plot: bool = False, inputs=()) -> Path:
    """Check that ``path`` can be written as a file; return it as a Path (nothing is created).

    ``plot``: the extension must be one matplotlib writes.  ``inputs``: files that must not
    be overwritten.  Raises InputError naming ``flag`` and the path.
    """
    p = Path(path)
    if str(path).endswith(("/", os.sep)) or p.is_dir():
        raise InputError(f"{_name(flag, path)}: is a folder; give a file name")
    if plot:
        ext = p.suffix.lower().lstrip(".")
        formats = plot_formats()
        if ext not in formats:
            raise InputError(f"{_name(flag, path)}: unknown plot format {p.suffix or '(no extension)'!r}; "
                             f"use one of {', '.join('.' + f for f in sorted(formats))}")
    for inp in inputs:
        if inp is not None and _same(p, Path(inp)):
            raise InputError(f"{_name(flag, path)}: is an input of this command; refusing to overwrite it")
    if p.exists() and not os.access(p, os.W_OK):
        raise InputError(f"{_name(flag, path)}: exists and is not writable")
    _check_parent(p, flag)
    return p


def probe_output_dir(path, flag: str | None = None, *, inputs=()) -> Path:
    """Check that ``path`` can be an output folder (existing, or creatable in an existing
    parent); return it as a Path.  ``inputs``: files or folders that must not overlap it."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{_name(flag, path)}: exists and is a file, not a folder")
    if p.is_dir():
        check_writable(p, f"{_name(flag, path)}: cannot write in it")
    else:
        _check_parent(p, flag)
    check_no_overlap(p, inputs, flag)
    return p


def check_no_overlap(out, inputs, flag: str | None = None) -> None:
    """Refuse an output folder ``out`` that is, holds or sits inside any of ``inputs``."""
    o = Path(out).resolve()
    for inp in inputs:
        if inp is None:
            continue
        i = Path(inp).resolve()
        if o == i:
            raise InputError(f"{_name(flag, out)}: is the input {inp}; give a new folder")
        if i.is_relative_to(o):
            raise InputError(f"{_name(flag, out)}: holds the input {inp}; writing there could destroy it")
        if o.is_relative_to(i) and i.is_dir():
            raise InputError(f"{_name(flag, out)}: is inside the input folder {inp}; give a folder outside it")


def check_not_current_folder(out, flag: str | None = None) -> None:
    """Refuse replacing the current folder (or one of its parents) as a whole."""
    o, cwd = Path(out).resolve(), Path.cwd().resolve()
    if cwd.is_relative_to(o):
        raise InputError(f"{_name(flag, out)}: is the current folder or holds it; give a new folder name "
                         f"(e.g. {flag or '--out'} my-output)")


# ------------------------------------------------------------ files as one unit
class OutputTransaction:
    """Write several output files as one unit (see the module docstring).

    ``with OutputTransaction() as tx: tx.write_text(path, text); fig.savefig(tx.path(png))``;
    on leaving the block without an error every file is renamed into place.
    """

    def __init__(self):
        self._pending = []  # (temporary, final)

    def path(self, final) -> Path:
        """A temporary path (same folder and extension) to write ``final``'s content to."""
        final = Path(final)
        fd, tmp = tempfile.mkstemp(prefix=f".{final.stem}.partial-", suffix=final.suffix,
                                   dir=final.parent if str(final.parent) else ".")
        os.close(fd)
        self._pending.append((Path(tmp), final))
        return Path(tmp)

    def write_text(self, final, text: str) -> None:
        self.path(final).write_text(text, encoding="utf-8")

    def commit(self) -> list:
        done = []
        for tmp, final in self._pending:
            os.chmod(tmp, normal_mode(False))
            os.replace(tmp, final)
            done.append(final)
        self._pending = []
        return done

    def abort(self) -> None:
        for tmp, _ in self._pending:
            try:
                tmp.unlink()
            except OSError:
                pass
        self._pending = []

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.commit()
        else:
            self.abort()
        return False


# ----------------------------------------------------------- whole folders
def _files_under(folder: Path) -> list:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if not p.is_dir())


def folder_is_output_of(folder, command: str, legacy_report_format: str | None = None,
                        legacy_patterns=()) -> tuple:
    """(True, []) if every file in ``folder`` was written by ``command``; else (False, strangers).

    Written files are those listed in the folder's manifest; a folder without one counts
    as an older output when its ``report.json`` has ``legacy_report_format`` and every file
    matches one of ``legacy_patterns`` (glob patterns relative to the folder).
    """
    folder = Path(folder)
    files = [f for f in _files_under(folder) if f != MANIFEST]
    try:
        manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
        if manifest.get("format") == MANIFEST_FORMAT and manifest.get("command") == command:
            known = set(manifest.get("files", []))
            strangers = [f for f in files if f not in known]
            return not strangers, strangers
    except (OSError, ValueError, AttributeError):
        pass
    try:
        is_report = json.loads((folder / "report.json").read_text(encoding="utf-8")).get("format") \
            == legacy_report_format
    except (OSError, ValueError, AttributeError):
        is_report = False
    from fnmatch import fnmatch

    strangers = [f for f in files if not any(fnmatch(f, pat) for pat in legacy_patterns)]
    if not is_report:
        return False, strangers or files
    return not strangers, strangers


def check_replaceable_folder(out, command: str, *, flag: str | None = None, inputs=(),
                             legacy_report_format: str | None = None, legacy_patterns=()) -> Path:
    """Refuse an OUT folder that cannot be replaced as a whole by ``command``'s output."""
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise InputError(f"{_name(flag, out)}: exists and is a file, not a folder")
    check_not_current_folder(p, flag)
    check_no_overlap(p, inputs, flag)
    _check_parent(p.resolve(), flag)
    if p.is_dir() and any(p.iterdir()):
        ok, strangers = folder_is_output_of(p, command, legacy_report_format, legacy_patterns)
        if not ok:
            shown = ", ".join(strangers[:5]) + (f" and {len(strangers) - 5} more" if len(strangers) > 5 else "")
            raise InputError(f"{_name(flag, out)}: exists and is not (only) a {command} output; it holds "
                             f"{shown}; refusing to overwrite it (give a new or empty folder)")
    return p


def replace_folder(out, writer, command: str, **check) -> Path:
    """Write a whole output folder: ``writer(tmp)`` fills a temporary sibling, a manifest
    is added, and the folder is swapped into ``out`` (an old ``out`` is removed only after
    the swap, and only if :func:`check_replaceable_folder` accepts it).  On any error the
    temporary folder is removed and ``out`` is left as it was."""
    out = check_replaceable_folder(out, command, **check)
    parent = out.resolve().parent
    name = out.resolve().name
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}.partial-", dir=parent))
    try:
        os.chmod(tmp, normal_mode(True))
        writer(tmp)
        manifest = {"format": MANIFEST_FORMAT, "command": command, "files": _files_under(tmp)}
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
        final = parent / name
        if final.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{name}.old-", dir=parent))
            os.rmdir(old)
            os.rename(final, old)
            os.rename(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out
