"""Issue 25's hostile cases on the newer surfaces (mappings, ``--scheduler``, exports, full disks, killed
processes, checkpoints): each asserts the exit code or exception, that the message names the flag, file or
key and the value with what is allowed, and that nothing was left half-written.

The command line runs in-process (``main([...])``) where the case fails before any work, as a subprocess
where the contract is about the process (exit codes, time to fail, tracebacks, signals).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import rotortrim
from rotortrim.adapters.mapping import MAX_DEPTH, MappingError, load_mapping, parse_mapping
from rotortrim.cli.main import main

SRC = str(Path(rotortrim.__file__).resolve().parents[1])


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def cli(*argv: str, timeout: float = 120.0, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``rotortrim ARGV`` as a user runs it: a process of its own."""
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "rotortrim", *argv], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=cwd)


# ----------------------------------------------------------------------------------- a. deep mappings

_HEAD = '[model]\nkind = "jsbsim"\naircraft = "ah1s"\n'


@pytest.mark.parametrize("body", [
    "[set]\na = " + "{b = " * 3000 + "1" + "}" * 3000,          # inline tables: the TOML parser recurses
    "name = " + "[" * 3000 + "]" * 3000,                          # arrays: the same
    "[set." + ".".join(["x"] * 3000) + "]\nk = 1",               # dotted tables: parsed, 3,000 deep
], ids=["inline-tables", "arrays", "dotted-tables"])
def test_mapping_nested_3000_deep_exits_2_naming_file_and_limit(tmp_path, capsys, body):
    path = tmp_path / "deep.toml"
    path.write_text(_HEAD + body + "\n", encoding="utf-8")
    with pytest.raises(MappingError) as info:
        load_mapping(path)
    assert str(path) in str(info.value) and f"at most {MAX_DEPTH}" in str(info.value)
    code, out, err = run(capsys, "trim", "--model", f"jsbsim:{path}")
    assert code == 2, err
    assert str(path) in err and f"at most {MAX_DEPTH}" in err and "Traceback" not in err


def test_parse_mapping_bounds_the_depth_of_a_dict():
    deep: dict = {"k": 1}
    for _ in range(5000):
        deep = {"x": deep}
    with pytest.raises(MappingError, match=f"<mine>: .*more than {MAX_DEPTH} levels"):
        parse_mapping({"model": {"kind": "jsbsim", "aircraft": "ah1s"}, "set": deep}, "<mine>")


def test_builtin_mapping_is_within_the_depth_limit():
    from rotortrim.adapters.mapping import builtin_mapping_path

    assert load_mapping(builtin_mapping_path("ah1s")).kind == "jsbsim"


# ----------------------------------------------------------------------------------- a/d. --scheduler

@pytest.mark.parametrize("address", ["not a url", "foo://host:8786", "tcp://host:notaport", "tcp://host",
                                     "tcp://host:0", "tcp://host:70000", "inproc://x"])
def test_malformed_scheduler_exits_2_when_the_flag_is_read(capsys, address):
    t0 = time.monotonic()
    code, _, err = run(capsys, "sweep", "--speed", "0:20:10", "--scheduler", address)
    assert code == 2
    assert "--scheduler" in err and repr(address) in err and "HOST:PORT" in err
    assert time.monotonic() - t0 < 5.0


def test_dask_and_tornado_log_lines_carry_no_traceback():
    """A worker lost mid-sweep makes tornado log 'Exception in callback' with its traceback (seen under load);
    the CLI's filter turns every such record into one line with the exception's type and text."""
    import io
    import logging

    from rotortrim.cli.scheduler import OneLine

    stream = io.StringIO()
    handler = logging.StreamHandler(stream)
    handler.addFilter(OneLine())
    log = logging.getLogger("rotortrim-test-one-line")
    log.addHandler(handler)
    log.propagate = False
    try:
        try:
            raise ConnectionError("worker tcp://127.0.0.1:1 lost")
        except ConnectionError:
            log.error("Exception in callback %r", "gather", exc_info=True)
    finally:
        log.removeHandler(handler)
    text = stream.getvalue()
    assert text == "Exception in callback 'gather' (ConnectionError: worker tcp://127.0.0.1:1 lost)\n"


def test_malformed_scheduler_as_a_process_no_hang_no_traceback():
    t0 = time.monotonic()
    res = cli("sweep", "--speed", "0:20:10", "--scheduler", "not a url", timeout=60)
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr and "__del__" not in res.stderr
    assert "--scheduler" in res.stderr and "'not a url'" in res.stderr
    assert time.monotonic() - t0 < 8.0  # the interpreter's start and the import, no 10 s wait


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_refused_scheduler_exits_2_at_once_without_traceback():
    pytest.importorskip("distributed")
    port = _free_port()  # nothing listens there now
    t0 = time.monotonic()
    res = cli("sweep", "--speed", "0:20:10", "--scheduler", f"tcp://127.0.0.1:{port}", timeout=60)
    assert res.returncode == 2, res.stderr
    assert f"--scheduler tcp://127.0.0.1:{port}: cannot reach" in res.stderr
    assert "Traceback" not in res.stderr
    assert time.monotonic() - t0 < 10.0  # refused at once: no 5 s connection timeout


def test_silent_scheduler_exits_2_within_the_stated_time():
    """A peer that accepts the connection and never answers (Dask's own timeout does not bound that)."""
    pytest.importorskip("distributed")
    from rotortrim.cli.scheduler import CONNECT_TIMEOUT_S

    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        port = server.getsockname()[1]
        t0 = time.monotonic()
        res = cli("sweep", "--speed", "0:20:10", "--scheduler", f"tcp://127.0.0.1:{port}", timeout=120)
        took = time.monotonic() - t0
    assert res.returncode == 2, res.stderr
    assert "no Dask scheduler replied" in res.stderr and "Traceback" not in res.stderr
    assert took < 3 * CONNECT_TIMEOUT_S + 10.0  # the stated bound, plus the interpreter's start


def test_a_real_scheduler_runs_the_sweep(tmp_path):
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                                       dashboard_address=None, scheduler_port=0)
    try:
        out = tmp_path / "dask.csv"
        res = cli("sweep", "--speed", "0:20:20", "--scheduler", cluster.scheduler_address, "--out", str(out),
                  "--no-progress", timeout=300)
    finally:
        cluster.close(timeout=20)
    assert res.returncode == 0, res.stderr
    assert out.is_file() and "Traceback" not in res.stderr


# ----------------------------------------------------------------------------------- b. late or unnamed

def test_export_one_speed_refused_before_the_trim(tmp_path, capsys):
    out = tmp_path / "t.xml"
    t0 = time.monotonic()
    code, _, err = run(capsys, "export", "jsbsim", "--model", "jsbsim:ah1s", "--speeds-kt", "60", "--out", str(out))
    assert code == 2
    assert "--speeds-kt" in err and "'60'" in err and "at least 2" in err
    assert time.monotonic() - t0 < 2.0 and not out.exists()  # no trim ran (one takes seconds)


def test_trim_model_plot_refused_before_the_trim(tmp_path, capsys):
    pytest.importorskip("jsbsim")
    js, png = tmp_path / "t.json", tmp_path / "t.png"
    code, _, err = run(capsys, "trim", "--model", "jsbsim:ah1s", "--speed", "60kt", "--altitude", "1000ft",
                       "--plot", str(png), "--json", str(js))
    assert code == 2 and "--plot" in err and "built-in model only" in err
    assert not js.exists() and not png.exists()  # refused before the trim: no JSON written either


def _limited(limit_bytes: int):
    """A child's preexec: files larger than ``limit_bytes`` cannot be written (EFBIG, as a full disk is
    ENOSPC), and SIGXFSZ does not kill it."""
    import resource
    import signal

    def pre() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return pre


def _cli_limited(limit_bytes: int, *argv: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "rotortrim", *argv], capture_output=True, text=True, timeout=300,
                          env=env, cwd=cwd, preexec_fn=_limited(limit_bytes))


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
@pytest.mark.parametrize("name", ["s.csv", "s.nc"])
def test_sweep_out_on_a_full_disk_names_the_flag_and_keeps_the_old_file(tmp_path, name):
    old = tmp_path / name
    old.write_text("the old file\n")
    res = _cli_limited(3000, "sweep", "--speed", "0:40:10", "--out", name, "--no-progress", "--checkpoint", "0.01",
                       cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert f"--out {name}: cannot write" in res.stderr and "Traceback" not in res.stderr
    assert old.read_text() == "the old file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]  # no temporary file left


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
def test_trim_json_on_a_full_disk_names_the_flag(tmp_path):
    res = _cli_limited(2000, "trim", "--speed", "20", "--json", "t.json", cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert "--json t.json: cannot write" in res.stderr and "Traceback" not in res.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_trim_json_dev_full_names_the_flag(capsys):
    code, _, err = run(capsys, "trim", "--speed", "20", "--json", "/dev/full")
    assert code == 2 and "--json /dev/full" in err and "No space left" in err


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_export_out_dev_full_names_the_flag(capsys):
    pytest.importorskip("jsbsim")
    code, _, err = run(capsys, "export", "jsbsim-ic", "--model", "jsbsim:ah1s", "--speed", "60kt", "--altitude",
                       "1000ft", "--out", "/dev/full")
    assert code == 2 and "--out /dev/full" in err and "No space left" in err


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
def test_export_out_on_a_full_disk_names_the_flag(tmp_path):
    pytest.importorskip("jsbsim")
    res = _cli_limited(300, "export", "jsbsim-ic", "--model", "jsbsim:ah1s", "--speed", "60kt", "--altitude",
                       "1000ft", "--out", "ic.xml", cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert "--out ic.xml: cannot write" in res.stderr and "Traceback" not in res.stderr
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------------- c. unranged inputs

_FMU_TIMING = {"model": {"kind": "fmu", "path": "x.fmu"}, "hold": {"switch": "hold"},
               "variables": [{"name": "a", "variable": "a", "lower": -1.0, "upper": 1.0}],
               "residuals": [{"name": "r", "variable": "r"}]}


@pytest.mark.parametrize("key, value", [("settle_s", 1e9), ("settle_s", -1.0), ("average_revolutions", 10**9),
                                        ("dt_s", 1e-9), ("dt_s", 1e-7), ("dt_s", 10.0), ("timeout_s", 1e9),
                                        ("period_s", 1e6)])
def test_mapping_timing_out_of_range_names_key_value_and_range(key, value):
    from rotortrim import limits

    timing = {"dt_s": 0.01, "period_s": 0.1, key: value}
    with pytest.raises(MappingError) as info:
        parse_mapping({**_FMU_TIMING, "timing": timing}, "m.toml")
    text = str(info.value)
    assert f"m.toml: timing.{key} = {value!r}" in text  # the value as written
    if not (key == "settle_s" and value < 0):  # a negative settling is refused as ">= 0" before the table
        assert limits.INPUTS[f"timing.{key}"].allowed() in text


def test_mapping_run_of_too_many_steps_refused_with_the_figure():
    with pytest.raises(MappingError, match=r"m.toml: timing: .* = 1.005e\+07 steps a run: outside .*1\.\.1e\+06"):
        parse_mapping({**_FMU_TIMING, "timing": {"dt_s": 1e-5, "settle_s": 100.0, "period_s": 0.1}}, "m.toml")
    ok = parse_mapping({**_FMU_TIMING, "timing": {"dt_s": 1e-3, "settle_s": 100.0, "period_s": 0.1}}, "m.toml")
    assert ok.timing.dt_s == 1e-3


def test_mapping_timing_refused_on_the_command_line_before_work(tmp_path, capsys):
    pytest.importorskip("jsbsim")
    from rotortrim.adapters.mapping import builtin_mapping_path

    text = builtin_mapping_path("ah1s").read_text(encoding="utf-8").replace("settle_s = 60.0", "settle_s = 1e9")
    path = tmp_path / "slow.toml"
    path.write_text(text, encoding="utf-8")
    t0 = time.monotonic()
    code, _, err = run(capsys, "trim", "--model", f"jsbsim:{path}", "--speed", "60kt", "--altitude", "1000ft")
    assert code == 2 and "timing.settle_s = 1000000000.0: is outside" in err and "0..3600 s" in err
    assert time.monotonic() - t0 < 10.0  # not 60-120 s of runs


@pytest.fixture(scope="module")
def trimmed():
    return rotortrim.trim("bell206", speed_m_s=20)


@pytest.mark.parametrize("kw, exc, match", [
    ({"pitch_deg": 1000}, ValueError, r"pitch_deg = 1000 deg: outside the physical range -90..90 deg"),
    ({"roll_deg": -91.0}, ValueError, r"roll_deg = -91 deg: outside the physical range -90..90 deg"),
    ({"roll_deg": "3"}, TypeError, r"roll_deg = '3': must be a real number"),
])
def test_simulate_checks_attitudes_as_the_cli(kw, exc, match):
    with pytest.raises(exc, match=match):
        rotortrim.simulate(revolutions=2, average_revolutions=1, **kw)


def test_simulate_accepts_attitudes_at_the_limit_and_numpy_scalars():
    import numpy as np

    run_ = rotortrim.simulate(pitch_deg=np.float32(5.0), roll_deg=np.int64(-3), revolutions=np.int64(2),
                              average_revolutions=1, record=False)
    assert run_.state is not None


@pytest.mark.parametrize("kw, exc, match", [
    ({"settle_revolutions": 10**6}, ValueError, r"settle_revolutions = 1000000: must be an integer in 1..100"),
    ({"average_revolutions": 0}, ValueError, r"average_revolutions = 0: must be an integer in 1..100"),
    ({"settle_revolutions": 2.5}, TypeError, r"settle_revolutions = 2.5: must be an integer"),
    ({"settle_revolutions": True}, TypeError, r"settle_revolutions = True: must be an integer"),
    ({"settle_revolutions": 2, "average_revolutions": 3}, ValueError, r"need average <= settle"),
])
def test_linearize_ranges_as_the_cli(trimmed, kw, exc, match):
    t0 = time.monotonic()
    with pytest.raises(exc, match=match):
        rotortrim.linearize(trimmed, **kw)
    assert time.monotonic() - t0 < 5.0  # refused before any run (a million revolutions would be hours)


def test_linearize_accepts_numpy_integers_as_trim_does(trimmed):
    import numpy as np

    a = rotortrim.linearize(trimmed, settle_revolutions=np.int64(4), average_revolutions=np.int32(2))
    b = rotortrim.linearize(trimmed, settle_revolutions=4, average_revolutions=2)
    assert np.array_equal(a.a, b.a) and np.array_equal(a.b, b.b)
    c = rotortrim.linearize(trimmed, settle_revolutions=4.0, average_revolutions=2.0)  # whole floats too
    assert np.array_equal(c.a, b.a)


# ----------------------------------------------------------------------------------- d. killed processes

def test_killed_parent_of_a_processes_sweep_leaves_no_live_workers(tmp_path):
    psutil = pytest.importorskip("psutil")
    import signal

    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen([sys.executable, "-m", "rotortrim", "sweep", "--speed", "0:60:1", "--altitude",
                             "0:3000:500", "--workers", "2", "--no-progress"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env, cwd=tmp_path)
    try:
        deadline, kids = time.monotonic() + 180, []
        while time.monotonic() < deadline and proc.poll() is None:
            kids = psutil.Process(proc.pid).children(recursive=True)
            if sum("spawn_main" in " ".join(k.cmdline()) for k in kids) >= 2:
                break
            time.sleep(0.2)
        workers = [k for k in kids if "spawn_main" in " ".join(k.cmdline())]
        assert len(workers) >= 2, "the pool's workers did not start"
        time.sleep(1.0)  # trimming now
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        t0, alive = time.monotonic(), kids
        while time.monotonic() - t0 < 30:
            alive = [k for k in kids if k.is_running() and k.status() != psutil.STATUS_ZOMBIE]
            if not alive:
                break
            time.sleep(0.1)
        assert not alive, f"left alive after {time.monotonic() - t0:.1f} s: {[k.cmdline()[-2:] for k in alive]}"
    finally:
        if proc.poll() is None:
            proc.kill()
        for k in kids:  # the sweep's own children only (never this process's resource tracker)
            with contextlib.suppress(psutil.NoSuchProcess):
                k.kill()


def test_stale_temporary_file_of_a_killed_writer_is_removed_at_the_next_write(tmp_path):
    from rotortrim._io import _owner, atomic_write_text

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    host = _owner().split("@", 1)[1]
    stale = tmp_path / f".out.json.p{int(dead.stdout)}@{host}.abc123.tmp"  # a killed writer's, full size
    stale.write_bytes(b"x" * 100_000)
    live = tmp_path / f".out.json.p{os.getpid()}@{host}.def456.tmp"  # a writer still at work (this process)
    live.write_text("partial")
    other_host = tmp_path / f".out.json.p{int(dead.stdout)}@{host}x.ghi789.tmp"  # a shared folder's other host
    other_host.write_text("theirs")
    unrelated = tmp_path / ".out.json.notours.tmp"
    unrelated.write_text("left alone")
    atomic_write_text(tmp_path / "out.json", "{}\n")
    assert (tmp_path / "out.json").read_text() == "{}\n"
    assert not stale.exists()
    assert live.exists() and other_host.exists() and unrelated.exists()


def test_temporary_file_names_carry_the_writer(tmp_path):
    from rotortrim._io import _owner, atomic_write

    seen = []
    atomic_write(tmp_path / "f.txt", lambda fh: (seen.extend(p.name for p in tmp_path.iterdir()), fh.write("x")))
    assert len(seen) == 1 and seen[0].startswith(f".f.txt.{_owner()}.") and seen[0].endswith(".tmp")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.txt"]


_INTERRUPT_SCRIPT = r"""
import sys, time
from rotortrim import sweeps as SW
from rotortrim.sweeps import engine
d = SW.define("bell206", [SW.SweepAxis("speed", [0.0, 5.0, 10.0, 15.0, 20.0, 25.0])], continuation=False)
raised = []
def progress(done, total, point):
    if done >= 2:
        raised.append(time.perf_counter())
        raise KeyboardInterrupt
try:
    engine.run_sweep(d, "serial", progress=progress)
except SW.SweepInterrupted as exc:
    ds = exc.dataset
    took = time.perf_counter() - raised[0]
    assert ds.attrs["points_finished"] == 2, ds.attrs
    print(f"{took:.4f}")
"""


def test_interrupted_sweep_makes_its_dataset_at_once():
    """The second after a Ctrl-C holds no lazy imports: xarray's first Dataset (0.4-1 s) is built before the
    work, so the finished points become a Dataset in milliseconds (measured here 0.01 s, before 0.5-1.3 s)."""
    pytest.importorskip("xarray")
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    res = subprocess.run([sys.executable, "-c", _INTERRUPT_SCRIPT], capture_output=True, text=True, timeout=300,
                         env=env)
    assert res.returncode == 0, res.stderr
    assert float(res.stdout.split()[-1]) < 0.3


def test_sigint_with_every_dask_worker_lost_stops_within_a_second(tmp_path):
    distributed = pytest.importorskip("distributed")
    psutil = pytest.importorskip("psutil")
    import signal

    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, protocol="tcp",
                                       dashboard_address=None)
    try:
        workers = [p for p in psutil.Process().children(recursive=True) if "spawn_main" in " ".join(p.cmdline())]
        env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
        out = tmp_path / "lost.csv"
        proc = subprocess.Popen([sys.executable, "-m", "rotortrim", "sweep", "--speed", "0:60:0.5", "--altitude",
                                 "0:3000:250", "--scheduler", cluster.scheduler_address, "--no-progress", "--out",
                                 str(out)], stdout=(tmp_path / "stdout.txt").open("w"), stderr=subprocess.PIPE,
                                text=True, env=env)
        time.sleep(10.0)  # started, trimming on the cluster's worker (1,573 points: not done yet)
        if proc.poll() is not None:
            early = (proc.stderr.read() if proc.stderr else "") + (tmp_path / "stdout.txt").read_text()
            pytest.fail(f"the sweep ended before its workers were lost ({proc.returncode}): {early}")
        for w in workers:  # every worker lost
            with contextlib.suppress(psutil.NoSuchProcess):
                w.kill()
        time.sleep(2.0)
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=30)
        took = time.monotonic() - t0
        err = proc.stderr.read() if proc.stderr else ""
    finally:
        cluster.close(timeout=20)
    assert code == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert out.is_file()
    # the contract is about 1 s (measured 0.47 s on a quiet machine, 2.0 s at load 5 on 2 cores; 2.4 s quiet before
    # the fix); the bound tells a prompt stop from a hang on a loaded machine, the figure is the benchmark's
    assert took < 5.0, f"stopped {took:.2f} s after SIGINT (contract: about 1 s; measured 0.47 s, before 2.4 s)"


# ----------------------------------------------------------------------------------- e. sparse checkpoints

@pytest.fixture(scope="module")
def small_sweep():
    from rotortrim import sweeps as SW
    from rotortrim.sweeps import engine

    d = SW.define("bell206", [SW.SweepAxis("speed", [0.0, 10.0, 20.0]), SW.SweepAxis("altitude", [0.0, 1000.0])])
    return d, engine.run_sweep(d, "serial")


def _partial(small_sweep, keep=(0, 3, 4)):
    from rotortrim.sweeps import engine

    d, full = small_sweep
    return engine.SweepResults(definition=d, points={i: full.points[i] for i in keep}, interrupted="interrupted")


def test_points_layout_gives_back_the_grid_exactly(small_sweep):
    import xarray as xr

    from rotortrim.sweeps import engine, files

    part = _partial(small_sweep)
    sparse = engine.to_dataset(part, layout="points")
    assert dict(sparse.sizes)["point"] == 3 and sparse.attrs["layout"] == "points"
    assert sparse["point"].values.tolist() == [0, 3, 4]
    xr.testing.assert_identical(files.grid_dataset(sparse), engine.to_dataset(part))
    with pytest.raises(ValueError, match="layout = 'sparse': allowed: grid, points"):
        engine.to_dataset(part, layout="sparse")


@pytest.mark.parametrize("ext", [".nc", ".csv", ".parquet"])
def test_points_file_resumes_exactly(small_sweep, tmp_path, ext):
    import numpy as np
    import xarray as xr

    from rotortrim.sweeps import engine, files

    d, _ = small_sweep
    part = _partial(small_sweep)
    dense, sparse = tmp_path / f"dense{ext}", tmp_path / f"sparse{ext}"
    files.write_results(engine.to_dataset(part), dense)
    files.write_results(engine.to_dataset(part, layout="points"), sparse)
    back = files.read_results(sparse)
    xr.testing.assert_identical(back, files.read_results(dense))
    engine.check_resume(back, d)
    got = engine.points_from_dataset(back, d)
    assert sorted(got) == [0, 3, 4]
    for i, pt in got.items():
        want = part.points[i]
        for f in ("x", "fun", "outputs"):
            assert np.array_equal(getattr(pt, f), getattr(want, f), equal_nan=True), (i, f)
        assert (pt.status, pt.message, pt.start, pt.iterations, pt.simulations, pt.rhs_evaluations,
                pt.residual_norm, pt.elapsed_s) == (want.status, want.message, want.start, want.iterations,
                                                    want.simulations, want.rhs_evaluations, want.residual_norm,
                                                    want.elapsed_s)


@pytest.mark.parametrize("ext", [".nc", ".csv"])
def test_checkpoint_of_a_million_point_grid_grows_with_the_points(small_sweep, tmp_path, ext):
    """1e6 grid points, 50 finished: the file is tens of kB (the grid's Dataset would be about 600 MB)."""
    import dataclasses

    from rotortrim import sweeps as SW
    from rotortrim.sweeps import engine, files

    _, full = small_sweep
    big = SW.define("bell206", [SW.SweepAxis("speed", [round(-149.9 + 0.3 * k, 6) for k in range(1000)]),
                                SW.SweepAxis("altitude", [10.0 * k for k in range(1000)])])
    assert big.plan.size == 10**6
    pt = full.points[0]
    done = {i: dataclasses.replace(pt, index=i) for i in range(0, 10**6, 20_000)}
    res = engine.SweepResults(definition=big, points=done, interrupted="in progress")
    t0 = time.monotonic()
    ds = engine.to_dataset(res, layout="points")
    path = tmp_path / f"ck{ext}"
    files.write_results(ds, path)
    took = time.monotonic() - t0
    assert path.stat().st_size < 200_000, path.stat().st_size
    assert took < 10.0
    ds_back = files.read_results(path)
    assert ds_back.attrs["points_finished"] == 50 and ds_back.sizes["speed_m_s"] == 1000
    assert sorted(engine.points_from_dataset(ds_back, big)) == sorted(done)


def test_damaged_points_file_is_refused_naming_it(small_sweep, tmp_path):
    from rotortrim.sweeps import engine, files

    path = tmp_path / "bad.csv"
    files.write_results(engine.to_dataset(_partial(small_sweep), layout="points"), path)
    header, first, *more = path.read_text(encoding="utf-8").split("\n")
    path.write_text("\n".join([header, "99" + first[first.index(","):], *more]), encoding="utf-8")
    # the sidecar made to match the edited CSV (an edit alone is refused by its SHA-256: test_results_csv.py):
    # the check under test is the point index's
    side = files.csv_sidecar(path)
    doc = json.loads(side.read_text(encoding="utf-8"))
    doc["csv_sha256"] = hashlib.sha256(path.read_bytes()).hexdigest()
    side.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(ValueError, match=r"bad.csv.*(point index|grid)"):
        files.read_results(path)
