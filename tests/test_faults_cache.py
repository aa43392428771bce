"""The compiled-loop cache's faults (drake_flex.compiled.native): a library
planted while the cache was open never runs after the cache is made
private; a full file system or a folder under a library's or record's
name is a CompileError with its reason (so a run falls back); an intact
library that does not load is built again; and a native backend asked
for where no compiler works says so, not "no symbolic form"."""

import errno
import os
import pathlib

from conftest import run_cli
import numpy as np
from pydrake.symbolic import Variable
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LinearSystem, VectorLogSink
import pytest

from drake_flex.compiled import codegen, native
from drake_flex.compiled.backends import compile_loop

x, t = Variable("x"), Variable("t")
OTHER_UID = 12345


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    folder.mkdir(mode=0o700)
    monkeypatch.setenv("DRAKE_FLEX_CACHE", str(folder))
    monkeypatch.setattr(native, "NOTES", [])
    monkeypatch.setattr(native, "LOADED", {})
    return folder


def _module(scale: float):
    """(source, parameters, library's name) of x' = scale x^2."""
    source, p = codegen.c_source(t, [x], [], {"rhs": [scale * x * x],
                                              "signals": [x]})
    return source, p, native.module_name(source, 1, 1, len(p))


def _rhs(source, p) -> float:
    out = np.empty(1)
    native.build(source, 1, 1, len(p)).rhs(0.0, np.array([2.0]),
                                           np.array(p, float), out)
    return float(out[0])


def _plant(library: pathlib.Path, marker: pathlib.Path, tmp_path) -> None:
    """A library whose loading leaves ``marker``, with a record that
    matches it."""
    planted = tmp_path / "planted.c"
    planted.write_text(
        "#include <stdio.h>\n__attribute__((constructor)) static void "
        f'f(void) {{ FILE *m = fopen("{marker}", "w"); if (m) fclose(m); }}\n')
    assert os.system(f"cc -shared -fPIC {planted} -o {library}") == 0
    library.with_name(library.name + ".sha256").write_text(
        native._digest(library) + "\n")


@pytest.mark.skipif(os.getuid() != 0, reason="planting as another user "
                    "needs chown")
def test_a_library_planted_while_the_cache_was_open_never_runs(
        cache, tmp_path):
    """The cache open to all (0777), another user plants a library and
    its matching record; the owner follows the advice (chmod 700): the
    planted library is not loaded (its constructor would leave a marker)
    but rebuilt, and the module computes its own function."""
    source, p, name = _module(1.5)
    os.chmod(cache, 0o777)
    library = cache / f"{name}{native.SUFFIX}"
    marker = tmp_path / "ran"
    _plant(library, marker, tmp_path)
    for path in (library, library.with_name(library.name + ".sha256")):
        os.chown(path, OTHER_UID, OTHER_UID)
    os.chmod(cache, 0o700)
    assert _rhs(source, p) == pytest.approx(6.0)
    assert not marker.exists()
    assert os.lstat(library).st_uid == os.getuid()


def test_a_record_others_may_write_is_not_trusted(cache, tmp_path):
    """A library and record of this user's, but the record writable by
    group and others (so anyone could have matched it): rebuilt."""
    source, p, name = _module(1.25)
    library = cache / f"{name}{native.SUFFIX}"
    marker = tmp_path / "ran"
    _plant(library, marker, tmp_path)
    os.chmod(library.with_name(library.name + ".sha256"), 0o666)
    assert _rhs(source, p) == pytest.approx(5.0)
    assert not marker.exists()


def test_a_full_file_system_is_a_compile_error_with_its_reason(
        cache, monkeypatch):
    """Writing the source fails with ENOSPC: a CompileError naming it
    (not an OSError's traceback), nothing left in the cache; the auto
    backend falls back to casadi and says why."""
    source, p, _ = _module(1.75)

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(pathlib.Path, "write_text", full)
    with pytest.raises(native.CompileError, match="No space left"):
        native.build(source, 1, 1, len(p))
    assert list(cache.iterdir()) == []
    builder = DiagramBuilder()
    decay = builder.AddSystem(LinearSystem([[-1.0]], np.zeros((1, 0)),
                                           [[1.0]], np.zeros((1, 0))))
    log = builder.AddSystem(VectorLogSink(1))
    builder.Connect(decay.get_output_port(), log.get_input_port())
    loop = compile_loop(builder.Build(), {"x": log}, "auto")
    assert "No space left" in loop.fallback and "casadi" in loop.fallback


@pytest.mark.parametrize("which", ["library", "record"])
def test_a_folder_under_the_name_is_a_compile_error(cache, which):
    source, p, name = _module(2.5)
    library = cache / f"{name}{native.SUFFIX}"
    folder = library if which == "library" else library.with_name(
        library.name + ".sha256")
    folder.mkdir()
    (folder / "keep").write_text("a user's file")
    with pytest.raises(native.CompileError, match="cannot write"):
        native.build(source, 1, 1, len(p))
    assert (folder / "keep").read_text() == "a user's file"


def test_an_intact_library_that_does_not_load_is_built_again(cache):
    """A library of this user's whose record matches but which is no
    shared object (a copy gone wrong): the next build replaces it."""
    source, p, name = _module(3.0)
    library = cache / f"{name}{native.SUFFIX}"
    library.write_bytes(b"not a shared object")
    os.chmod(library, 0o700)
    record = library.with_name(library.name + ".sha256")
    record.write_text(native._digest(library) + "\n")
    os.chmod(record, 0o600)
    assert _rhs(source, p) == pytest.approx(12.0)


def test_native_asked_for_without_a_compiler_says_so(tmp_path):
    """CC=false and fast_path_backend native on a fresh cache: the run
    goes on on the Python systems, and the reason named is the
    compiler's failure, not a missing symbolic form."""
    res = run_cli("--plant", "rigid2", "--ctrl", "pd", "--set",
                  "fast_path_backend=native", "--set", "duration=0.2",
                  "--out", str(tmp_path / "out"),
                  env={"CC": "false",
                       "DRAKE_FLEX_CACHE": str(tmp_path / "cache")})
    assert res.returncode == 0, res.stderr
    assert "native backend cannot be built here: false failed" in \
        res.stderr
    assert "no symbolic form" not in res.stderr
