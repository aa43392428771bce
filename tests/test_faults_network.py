"""Meshcat's host (``--meshcat-host``): a name that does not resolve, an
address of another machine, or a lookup that hangs is one line and exit
2 before the run, within seconds (Drake's Meshcat retried such a host
for minutes, deaf to Ctrl-C); nothing is written."""

import socket
import time

from conftest import run_cli
import pytest

from drake_flex.systems import visualization


@pytest.mark.parametrize("host", ["no.such.host.invalid", "192.0.2.1",
                                  "a" * 100_000])
def test_a_host_meshcat_cannot_listen_on_is_one_line(tmp_path, host):
    out = tmp_path / "never"
    res = run_cli("--plant", "rigid2", "--ctrl", "pd", "--meshcat-host",
                  host, "--html", str(tmp_path / "rec.html"), "--set",
                  "duration=0.2", "--out", str(out), timeout=60)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr[-400:]
    assert "Meshcat cannot start here: host" in lines[0]
    assert len(lines[0]) <= 250
    assert not out.exists() and not (tmp_path / "rec.html").exists()


def test_a_lookup_that_hangs_is_cut_short(monkeypatch):
    monkeypatch.setattr(visualization, "RESOLVE_SECONDS", 0.2)
    monkeypatch.setattr(socket, "getaddrinfo",
                        lambda *args, **kwargs: time.sleep(5))
    start = time.monotonic()
    with pytest.raises(RuntimeError, match="did not resolve within 0.2 s"):
        visualization.listenable("slow.example")
    assert time.monotonic() - start < 2.0


@pytest.mark.parametrize("host", ["localhost", "127.0.0.1", "0.0.0.0", "*"])
def test_this_machines_addresses_are_listenable(host):
    visualization.listenable(host)
