"""Writing results without losing anything: checked targets, atomic files, a swapped-in site.

Every file apo_kb writes for a user goes through :class:`FileOutput` (a result file, a
figure, a graph) or :class:`SiteOutput` (the HTML catalogue).  Both are opened *before*
the long work of a run, so a target that is refused or cannot be written is reported
at once, and both write into a temporary file or folder beside the target that is
renamed into place only when the whole output is complete.  The guarantees:

* a target that is an input of the run (a catalogue file, a mesh, an instance file), a
  folder that holds inputs (the catalogue or a parent of it), or ``-o`` naming the same
  file twice is refused, and nothing is written;
* a file target that is a folder, or that lies in a folder that does not exist, is
  refused; a folder that the process cannot write to is reported before any work;
* a site target that exists must be a previous apo-kb site (it has :data:`SITE_MARKER`,
  or the layout of a site built before the marker existed) or an empty folder;
* the old file or site stays whole until the new one replaces it in one rename; a run
  that fails leaves an existing target as it was (a new target is still written, since
  nothing is lost by it); concurrent builds of one site each stage in their own folder
  and swap in under a lock, so the survivor is one complete site.

Example:
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> out = FileOutput.open(folder / "plan.json", Inputs.of(folder / "catalog"))
    >>> out.commit('{"ok": true}')
    True
    >>> (folder / "plan.json").read_text()
    '{"ok": true}'
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from apo_kb.exceptions import ApoKbError

__all__ = [
    "SITE_MARKER",
    "FileOutput",
    "Inputs",
    "OutputError",
    "OutputSet",
    "SiteOutput",
    "folder_refusal",
    "is_site",
    "write_new_folder",
]

SITE_MARKER = ".apo-kb-site"
"""File that every built site holds; a folder with it may be replaced by a new build."""

_OLD_SITE_FILES = ("index.html", "search-index.js", "assets")
"""A site built before :data:`SITE_MARKER` existed has all of these."""

_CATALOG_SUFFIXES = (".yaml", ".yml")
"""Endings of catalogue files: an output ending so inside a catalogue folder would be read
as a catalogue file by the next run (the folder walk reads ``*.yaml``; ``.yml`` is refused
too, since the CLI reads a file of either ending named on its command line)."""


class OutputError(ApoKbError):
    """An output target is refused or cannot be written; the message says which and why."""

    @classmethod
    def cannot_write(cls, target: Path, error: OSError) -> OutputError:
        """The error for an ``OSError`` met while writing ``target``."""
        reason = error.strerror or type(error).__name__
        return cls(f"{target}: cannot write there: {reason}; nothing was written")


def _real(path: Path) -> Path:
    return path.resolve(strict=False)


@dataclass(frozen=True)
class Inputs:
    """What a run reads: output targets must leave all of it alone."""

    folders: frozenset[Path] = frozenset()
    """Catalogue folders named or implied (resolved)."""

    files: frozenset[Path] = frozenset()
    """Files read (resolved): catalogue files, instance files, meshes."""

    @classmethod
    def of(cls, *paths: Path, files: Iterable[Path] = ()) -> Inputs:
        """Inputs from catalogue paths (folders or files) and further files read."""
        folders = {_real(p) for p in paths if p.is_dir()}
        read = {_real(p) for p in paths if not p.is_dir()} | {_real(f) for f in files}
        return cls(frozenset(folders), frozenset(read))

    def __or__(self, other: Inputs) -> Inputs:
        """What two sources of inputs read together."""
        return Inputs(self.folders | other.folders, self.files | other.files)

    def refusal(self, target: Path) -> str | None:
        """Why ``target`` must not be written (None: it may be)."""
        real = _real(target)
        if real in self.files:
            return "it is an input of this run"
        if real in self.folders:
            return "it is a catalogue folder of this run"
        for group, what in ((self.folders, "a catalogue folder"), (self.files, "an input")):
            inside = sorted(item for item in group if item.is_relative_to(real))
            if inside:
                return f"it holds {what} of this run ({inside[0]})"
        if real.suffix.lower() in _CATALOG_SUFFIXES and any(
            real.is_relative_to(folder) for folder in self.folders
        ):
            return (
                "it is inside a catalogue folder, so the next run would read it as a catalogue file"
            )
        return None


def _refuse(target: Path, reason: str) -> OutputError:
    return OutputError(f"{target}: refused: {reason}; nothing was written")


def _mode_for(target: Path) -> int:
    """The permission bits a new file gets (an existing target's own, else 0o666 less umask)."""
    try:
        return target.stat().st_mode & 0o777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


@dataclass
class FileOutput:
    """One output file, written atomically: a temporary file beside it, renamed on commit.

    Open it with :meth:`open` before the run's work; then :meth:`commit` or :meth:`discard`.
    """

    target: Path
    """The file to write, as the user named it."""

    temporary: Path
    """The temporary file beside it (already created, so the folder is known writable)."""

    existed: bool
    """Whether the target existed when the output was opened."""

    @classmethod
    def open(cls, target: Path, inputs: Inputs, *, others: Iterable[Path] = ()) -> FileOutput:
        """Check ``target`` against the run's inputs and create its temporary file.

        Args:
            target: the file to write.
            inputs: what the run reads.
            others: targets of the same run already opened (the same file twice is refused).

        Raises:
            OutputError: when the target is refused or its folder cannot be written.
        """
        reason = inputs.refusal(target)
        if reason is None and _real(target) in {_real(o) for o in others}:
            reason = "another output of this run is written there"
        if reason is None and target.is_dir():
            reason = "it is a folder; name a file"
        if reason is None and not target.parent.is_dir():
            reason = f"the folder {target.parent} does not exist"
        if reason is not None:
            raise _refuse(target, reason)
        try:
            handle, name = tempfile.mkstemp(
                dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"
            )
        except OSError as error:
            raise OutputError.cannot_write(target, error) from error
        os.close(handle)
        return cls(target, Path(name), target.exists())

    def commit(self, text: str, *, succeeded: bool = True) -> bool:
        """Write ``text`` and rename it into place; return whether the target was written.

        After a run that did not succeed, an existing target is kept as it was (nothing
        is lost) and False is returned.

        Raises:
            OutputError: when writing fails (a full device); the target is then untouched.
        """
        if self.existed and not succeeded:
            self.discard()
            return False
        try:
            with open(self.temporary, "w", encoding="utf-8", newline="\n") as stream:
                stream.write(text)
                stream.flush()
                os.fsync(stream.fileno())
            os.chmod(self.temporary, _mode_for(self.target))
            os.replace(self.temporary, self.target)
        except OSError as error:
            self.discard()
            raise OutputError.cannot_write(self.target, error) from error
        return True

    def discard(self) -> None:
        """Remove the temporary file; the target stays as it was."""
        with contextlib.suppress(FileNotFoundError):
            self.temporary.unlink()


def folder_refusal(target: Path, inputs: Inputs) -> str | None:
    """Why :func:`write_new_folder` refuses ``target`` (None: it may write there)."""
    reason = inputs.refusal(target)
    if reason is None and any(_real(target).is_relative_to(f) for f in inputs.folders):
        reason = "it is inside a catalogue folder, so the next run would read its files"
    if reason is None and target.exists() and (not target.is_dir() or any(target.iterdir())):
        reason = "it exists and is not an empty folder; name a new folder"
    if reason is None and not target.parent.is_dir():
        reason = f"the folder {target.parent} does not exist"
    return reason


def write_new_folder(target: Path, files: dict[str, str], inputs: Inputs) -> None:
    """Write ``files`` (relative path → text) as a new folder ``target``, staged beside it
    and renamed into place whole.

    Refused, with nothing written: a target that exists and is not an empty folder (a
    folder of drafts the user may have edited is never replaced), one that holds an
    input or lies inside a catalogue folder of the run, and one whose parent folder does
    not exist.

    Raises:
        OutputError: saying why the target is refused or cannot be written.
    """
    reason = folder_refusal(target, inputs)
    if reason is not None:
        raise _refuse(target, reason)
    try:
        stage = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"))
    except OSError as error:
        raise OutputError.cannot_write(target, error) from error
    try:
        for relative, text in files.items():
            path = stage / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8", newline="\n")
        stage.chmod(0o777 & ~_umask())
        if target.exists():
            target.rmdir()  # empty, checked above
        os.rename(stage, target)
    except OSError as error:
        shutil.rmtree(stage, ignore_errors=True)
        raise OutputError.cannot_write(target, error) from error


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def is_site(folder: Path) -> bool:
    """Whether ``folder`` is a site apo-kb built (so a new build may replace it)."""
    if (folder / SITE_MARKER).is_file():
        return True
    return all((folder / name).exists() for name in _OLD_SITE_FILES)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``folder`` (the site's parent) while swapping."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock, the renames stay atomic
        yield
        return
    handle = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(handle, fcntl.LOCK_EX)
        yield
    finally:
        os.close(handle)  # closing releases the lock


@dataclass
class SiteOutput:
    """An output folder (the HTML catalogue), built in a staging folder of this process and
    swapped in whole."""

    target: Path
    """The site folder, as the user named it."""

    staging: Path
    """This process's staging folder beside the target."""

    files: list[str] = field(default_factory=list)
    """Site-relative paths written so far."""

    @classmethod
    def open(cls, target: Path, inputs: Inputs) -> SiteOutput:
        """Check ``target`` and create the staging folder (creating missing parents).

        Raises:
            OutputError: when the target is refused or cannot be written.
        """
        reason = inputs.refusal(target)
        if reason is None and target.exists() and not target.is_dir():
            reason = "it is a file; the site is a folder"
        if reason is None and target.is_dir() and any(target.iterdir()) and not is_site(target):
            reason = (
                "the folder holds files that are not an apo-kb site; name a new or empty "
                "folder, or a site apo-kb built"
            )
        if reason is not None:
            raise _refuse(target, reason)
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            staging = tempfile.mkdtemp(
                dir=target.parent, prefix=f".{target.name}.building-{os.getpid()}-"
            )
        except OSError as error:
            raise OutputError.cannot_write(target, error) from error
        return cls(target, Path(staging))

    def write(self, relative: str, text: str) -> None:
        """Write one file of the site into the staging folder.

        Raises:
            OutputError: when writing fails; the staging folder is removed.
        """
        path = self.staging / relative
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8", newline="\n")
        except OSError as error:
            self.discard()
            raise OutputError.cannot_write(self.target, error) from error
        self.files.append(relative)

    def commit(self) -> None:
        """Swap the complete staging folder in for the target, under the parent's lock.

        Raises:
            OutputError: when the target changed into something that is not a site while
                this build ran, or a rename fails; the old site then stays.
        """
        (self.staging / SITE_MARKER).write_text("apo-kb site\n", encoding="utf-8")
        parent = self.target.parent
        with _locked(parent):
            self._remove_stale(parent)
            old = self.staging.with_name(self.staging.name + ".old")
            try:
                if self.target.exists():
                    if not self.target.is_dir() or (
                        any(self.target.iterdir()) and not is_site(self.target)
                    ):
                        self.discard()
                        raise _refuse(self.target, "it is no longer a site apo-kb built")
                    self.target.rename(old)
                try:
                    self.staging.rename(self.target)
                except OSError:
                    if old.exists():
                        old.rename(self.target)
                    raise
            except OSError as error:
                self.discard()
                raise OutputError.cannot_write(self.target, error) from error
            shutil.rmtree(old, ignore_errors=True)

    def _remove_stale(self, parent: Path) -> None:
        """Staging folders of builds whose process is gone (killed mid-build)."""
        prefix = f".{self.target.name}.building-"
        for folder in parent.glob(prefix + "*"):
            pid = folder.name[len(prefix) :].split("-", 1)[0]
            if folder != self.staging and pid.isdigit() and not _alive(int(pid)):
                shutil.rmtree(folder, ignore_errors=True)

    def discard(self) -> None:
        """Remove the staging folder; the target stays as it was."""
        shutil.rmtree(self.staging, ignore_errors=True)


@dataclass
class OutputSet:
    """The output files of one run, opened together before its work.

    Used as a context manager: whatever is not committed when the block ends (an error,
    Ctrl-C) is discarded, so no temporary file is left and no target is changed.
    """

    inputs: Inputs
    """What the run reads."""

    opened: list[FileOutput] = field(default_factory=list)
    """The outputs opened so far."""

    def open(self, target: str | Path | None) -> FileOutput | None:
        """Open ``target`` (None: no such output was asked for).

        Raises:
            OutputError: as :meth:`FileOutput.open`.
        """
        if target is None:
            return None
        output = FileOutput.open(Path(target), self.inputs, others=[o.target for o in self.opened])
        self.opened.append(output)
        return output

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, *exc: object) -> None:
        for output in self.opened:
            output.discard()
