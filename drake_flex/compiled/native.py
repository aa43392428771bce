"""Compile generated C into a plain shared library, cached on disk, and
load it with ctypes.

The fast path's native backend (drake_flex.compiled.backends.native) writes the
closed loop's derivatives and signals as C (drake_flex.compiled.codegen); this
module adds the C entry points (sizes ``n``, ``m``, ``n_p``) and builds
the library with the machine's C compiler, once per distinct source: it is
kept under the cache folder by the source's hash, so the next run of the
same loop only loads it. No Python headers are needed. The loaded
``Library`` has::

    rhs(t, x, p, out)                    out = f(t, x; p)       (one state)
    rhs_at(times, states, p, out)        out[k] = f(t_k, x_k; p)  (k samples)
    signals(times, states, p, out)       out[k] = s(t_k, x_k; p)
    first_violation(x, limits) -> int    first i with x_i not finite or
                                         |x_i| > limits_i, else -1
    advance(t_to, w, p, opts, limits, grid, samples, stats, x_to) -> int
                                         Dormand-Prince 5(4) from the
                                         integrator state w's time to
                                         t_to (drake_flex/dopri5.c)

p is the parameter vector drake_flex.compiled.codegen returned with the source
(loops that differ only in their numbers share a library). Arguments are
C-contiguous float64 numpy arrays, checked for size before the call. The
cache folder is ``$DRAKE_FLEX_CACHE``, else ``$XDG_CACHE_HOME/drake_flex``,
else ``~/.cache/drake_flex``; a library is only loaded from a folder owned
by this user with mode 0700 (``module_folder``), and only when the library
and the record written beside it when it was built are regular files
owned by this user that nobody else may write (a file planted while the
folder was open to others stays the planter's, after a ``chmod 700`` as
well) and the library's SHA-256 is the record's. A library that cannot
be written (a full file system, a folder under its name) is a
CompileError naming why, so the run falls back; one that is intact but
does not load is built again once.
``CompileError`` (a RuntimeError) says why a library could not be built:
no compiler, a compiler error, a library that cannot be loaded.
"""

import hashlib
import os
from pathlib import Path
import shutil
import stat
import subprocess
import sysconfig
import tempfile

from drake_flex.compiled.native_library import Library
from drake_flex.compiled.native_template import TEMPLATE


class CompileError(RuntimeError):
    """The native library could not be built or loaded here."""


def cache_dir() -> Path:
    """Where compiled modules are kept (see the module doc)."""
    if os.environ.get("DRAKE_FLEX_CACHE"):
        return Path(os.environ["DRAKE_FLEX_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "drake_flex"


def compiler() -> str:
    """The C compiler: ``$CC``, else Python's own, else ``cc``; raises
    CompileError when none is on PATH."""
    for candidate in (os.environ.get("CC"),
                      (sysconfig.get_config_var("CC") or "").split(" ")[0],
                      "cc", "gcc"):
        if candidate and shutil.which(candidate):
            return candidate
    raise CompileError("no C compiler found (set CC, or install gcc)")


# scipy's RK45 in C, integrating the loop between a Drake system's updates
_INTEGRATOR = (Path(__file__).parent / "dopri5.c").read_text()

SUFFIX = ".so"


def module_name(functions: str, n: int, m: int, n_p: int) -> str:
    """The library's name: a hash of everything it depends on, this
    template and the functions, the sizes and the machine it is built
    for."""
    key = "\n".join([sysconfig.get_platform(), TEMPLATE, _INTEGRATOR,
                     functions, f"{n} {m} {n_p}"])
    return "drake_flex_loop_" + hashlib.sha1(key.encode()).hexdigest()[:20]


NOTES: list[str] = []  # why a cache folder was passed over (run metrics)


def _not_private(folder: Path) -> str | None:
    """Why ``folder`` may not hold modules this process loads, or None: it
    must be a real folder (no symbolic link), owned by this user, that
    nobody else could write to; it is then made 0700."""
    try:
        st = os.lstat(folder)
    except OSError as err:
        return err.strerror or str(err)
    if stat.S_ISLNK(st.st_mode):
        return "it is a symbolic link"
    if not stat.S_ISDIR(st.st_mode):
        return "it is not a folder"
    if st.st_uid != os.getuid():
        return f"it is owned by uid {st.st_uid}, not {os.getuid()}"
    if st.st_mode & 0o022:  # others could have written into it
        return (f"its mode is {stat.S_IMODE(st.st_mode):04o}: group or "
                "others may write to it (delete it, or chmod 700 it)")
    if st.st_mode & 0o077:  # readable by others only: nobody else wrote
        os.chmod(folder, 0o700)
    return None


def _private(folder: Path) -> str | None:
    """Create ``folder`` (0700) if missing; why it cannot be used, or
    None."""
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        folder.mkdir(mode=0o700)
    except FileExistsError:
        pass
    except OSError as err:
        return err.strerror or str(err)
    reason = _not_private(folder)
    if reason is None and not os.access(folder, os.W_OK | os.X_OK):
        reason = "it is not writable"
    return reason


def module_folder() -> Path:
    """The folder modules are built into and loaded from: the cache folder
    (module doc) if it is private to this user, else
    ``drake_flex_<uid>`` under the system's temporary folder if that is,
    else a new private temporary folder (this process only). Each folder
    passed over is named, with the reason, in ``NOTES``."""
    shared = Path(tempfile.gettempdir()) / f"drake_flex_{os.getuid()}"
    for folder in (cache_dir(), shared):
        reason = _private(folder)
        if reason is None:
            return folder
        note = f"module cache {folder} not used: {reason}"
        if note not in NOTES:
            NOTES.append(note)
    return Path(tempfile.mkdtemp(prefix="drake_flex_"))


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _ours(path: Path) -> bool:
    """Whether ``path`` is a regular file (no link) owned by this user
    that group and others may not write."""
    try:
        st = os.lstat(path)
    except OSError:
        return False
    return stat.S_ISREG(st.st_mode) and st.st_uid == os.getuid() and \
        not st.st_mode & 0o022


def _record(library: Path) -> Path:
    return library.with_name(library.name + ".sha256")


def _intact(library: Path) -> bool:
    """Whether ``library`` is a file a build of this user wrote (module
    doc): it and its record are this user's own files, and its SHA-256
    is the recorded one (a damaged, truncated, replaced or planted
    library is not loaded)."""
    record = _record(library)
    if not (_ours(library) and _ours(record)):
        return False
    try:
        return record.read_text().strip() == _digest(library)
    except (OSError, UnicodeDecodeError):
        return False


def _remove(library: Path) -> None:
    """The library and its record gone (a folder under either name is a
    user's, and left alone)."""
    for path in (library, _record(library)):
        try:
            if not stat.S_ISDIR(os.lstat(path).st_mode):
                path.unlink()
        except OSError:
            pass


LOADED: dict[str, Library] = {}  # name -> library loaded by this process


def build(functions: str, n: int, m: int, n_p: int) -> Library:
    """The library for ``functions`` (C defining ``rhs`` with n outputs
    and ``signals`` with m outputs, both reading n_p parameters),
    compiled or from the cache (a private folder, the library checked
    against its recorded hash before it is loaded, rebuilt otherwise)."""
    name = module_name(functions, n, m, n_p)
    if name in LOADED:
        return LOADED[name]
    library = module_folder() / f"{name}{SUFFIX}"
    source = TEMPLATE % {"functions": functions + _INTEGRATOR, "n": n,
                         "m": m, "np": n_p}
    for again in (False, True):
        fresh = not _intact(library)
        if fresh:
            _compile(source, library)
        try:
            loaded = Library(library)
            break
        except (OSError, AttributeError) as err:
            if fresh or again:  # e.g. a noexec cache folder
                raise CompileError(f"cannot load {library}: "
                                   f"{str(err).splitlines()[0]}") from None
            _remove(library)  # an intact file that does not load: anew
    LOADED[name] = loaded
    return loaded


def build_casadi(function):
    """A CasADi function (of SX, expanded) compiled to C by CasADi's own
    code generator and built, cached and checked as ``build``'s
    libraries are (optimised at -O1: CasADi's advice for its large
    generated sources), loaded back as a CasADi ``external`` function of
    the same inputs and outputs; CompileError when it cannot be."""
    import casadi

    name = function.name()
    generator = casadi.CodeGenerator(f"{name}.c")
    generator.add(function)
    source = generator.dump()
    key = "\n".join([sysconfig.get_platform(), "-O1", source])
    library = module_folder() / (
        "drake_flex_casadi_" + hashlib.sha1(key.encode()).hexdigest()[:20]
        + SUFFIX)
    if library.name in LOADED:
        return LOADED[library.name]
    for again in (False, True):
        fresh = not _intact(library)
        if fresh:
            _compile(source, library, "-O1")
        try:
            loaded = casadi.external(name, str(library))
            break
        except RuntimeError as err:
            if fresh or again:
                raise CompileError(f"cannot load {library}: "
                                   f"{str(err).splitlines()[0][:120]}"
                                   ) from None
            _remove(library)
    LOADED[library.name] = loaded
    return loaded


def _compile(source: str, library: Path, optimise: str = "-O2") -> None:
    """Build ``source`` into ``library`` with its record (the record
    first); CompileError when it cannot be built or written."""
    cc = compiler()
    try:
        _write(cc, source, library, optimise)
    except OSError as err:  # a full file system, a folder under the name
        raise CompileError(f"cannot write {library.name} in "
                           f"{library.parent}: "
                           f"{err.strerror or type(err).__name__}") from None


def _write(cc: str, source: str, library: Path, optimise: str) -> None:
    with tempfile.TemporaryDirectory(dir=library.parent) as tmp:
        c_file = Path(tmp) / "loop.c"
        c_file.write_text(source)
        out = Path(tmp) / library.name
        result = subprocess.run(
            [cc, optimise, "-shared", "-fPIC", "-fno-math-errno",
             str(c_file), "-o", str(out), "-lm"],
            capture_output=True, text=True)
        if result.returncode != 0:
            first = (result.stderr.strip().splitlines() or [
                f"exit status {result.returncode}, no message"])[0]
            raise CompileError(f"{cc} failed: {first[:160]}")
        if not out.is_file():  # CC=true: "succeeded", built nothing
            raise CompileError(f"{cc} exited 0 but wrote no library")
        os.chmod(out, 0o700)
        record = Path(tmp) / (library.name + ".sha256")
        record.write_text(_digest(out) + "\n")
        os.chmod(record, 0o600)
        # the record first: a library is only ever loaded beside its own
        # record (a concurrent builder writes the same bytes)
        os.replace(record, library.with_name(record.name))
        os.replace(out, library)
