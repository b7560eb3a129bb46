"""Issue 19, the batch part: what simulate_many, sweep_hop, load_sweep and `biobiped sweep`
do with damaged checkpoints, grids and outputs too large to allocate, overflowing or mistyped
arguments, unreachable schedulers and Ctrl-C. Every refusal is a TypeError or ValueError that
names the argument, the file or the limit (the CLI: one line on stderr, exit 2); valid input
gives the same numbers as before, bit for bit. Runs are 0.2 s on grids of a few points."""
import os
import pickle
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import biobiped
from biobiped import batch
from biobiped.cli import main
from biobiped.cli import sweep as cli_sweep

DUR = 0.2
GRID = {"gas.k": [2000.0, 8000.0, 32000.0], "gas.attach_x": [-0.05, -0.03]}
CHUNK = 2                                   # 6 runs: 3 chunks


def sweep(**kw):
    kw.setdefault("progress", False)
    return biobiped.sweep_hop(4, GRID, duration=DUR, chunk=CHUNK, **kw)


@pytest.fixture(scope="module")
def reference():
    return sweep(threads=1)


def assert_same(a, b):
    for m in b.metrics:
        np.testing.assert_array_equal(a[m].values, b[m].values)
    np.testing.assert_array_equal(a.failed, b.failed)
    np.testing.assert_array_equal(a.flights, b.flights)
    assert (a.messages == b.messages).all()


@pytest.fixture
def counted(monkeypatch):
    """The chunks sweep_hop computes (on its own threads), counted."""
    calls = []
    real = batch._sweep_chunk

    def chunk(*args):
        calls.append(len(args[2]))
        return real(*args)
    monkeypatch.setattr(batch, "_sweep_chunk", chunk)
    return calls


@pytest.fixture
def complete(tmp_path, reference):
    """A finished checkpoint of the sweep: (path, its bytes)."""
    ck = tmp_path / "ck.npz"
    assert_same(sweep(checkpoint=ck), reference)
    return ck, ck.read_bytes()


# ---- overflows and types ------------------------------------------------------------------------

def test_threads_overflow_names_the_argument():
    c = biobiped.experiment(4)
    with pytest.raises(ValueError, match=r"^threads: expected None or an int from 1 to "
                                         r"2147483647 .*got 1099511627776"):
        biobiped.simulate_many([c], DUR, threads=2**40)
    with pytest.raises(ValueError, match=r"^threads: .*got an int of 401 digits"):
        sweep(threads=10**400)


def test_a_single_config_is_not_a_batch():
    with pytest.raises(TypeError, match=r"configs: expected a sequence of SimConfig, got a "
                                        r"single SimConfig; pass \[config\]"):
        biobiped.simulate_many(biobiped.experiment(3))
    with pytest.raises(TypeError, match="configs: expected a sequence of SimConfig, got int"):
        biobiped.simulate_many(3)


BAD_NUMBERS = [(True, TypeError, "expected a number of"),
               ("1", TypeError, "expected a number of"),
               (float("nan"), ValueError, "must be"),
               (float("inf"), ValueError, "must be"),
               (10**400, ValueError, "too large for a float")]


@pytest.mark.parametrize("value, kind, message", BAD_NUMBERS,
                         ids=["bool", "str", "nan", "inf", "10**400"])
def test_duration_and_rate_are_checked(value, kind, message):
    c = biobiped.experiment(4)
    with pytest.raises(kind, match=f"^duration: .*{message}"):
        biobiped.simulate_many([c], value)
    with pytest.raises(kind, match=f"^rate: .*{message}"):
        biobiped.simulate_many([c], DUR, rate=value)
    with pytest.raises(kind, match=f"^duration: .*{message}"):
        biobiped.sweep_hop(4, GRID, duration=value)


@pytest.mark.parametrize("value", [True, "2", float("nan"), float("inf"), 0, -3])
def test_chunk_is_checked(value):
    with pytest.raises(ValueError, match=r"^chunk: expected None or an int >= 1"):
        biobiped.sweep_hop(4, GRID, duration=DUR, chunk=value)
    with pytest.raises(ValueError, match=r"^chunk: expected None or an int >= 1"):
        biobiped.simulate_many([biobiped.experiment(4)], DUR, chunk=value,
                               executor=ThreadPoolExecutor(1))


def test_huge_chunk_is_one_chunk(reference):
    got = biobiped.sweep_hop(4, GRID, duration=DUR, chunk=10**400, threads=1, progress=False)
    assert got.info["chunks"] == 1
    assert_same(got, reference)


# ---- sizes ------------------------------------------------------------------------------------

def test_simulate_many_checks_its_output_memory_before_allocating():
    c = biobiped.experiment(4)
    t0 = time.monotonic()
    nch = len(biobiped.sim.CHANNELS)
    gib = 40000001 * nch * 8 / 2**30
    with pytest.raises(ValueError, match=rf"rate: 1 runs x 40000001 rows .* x {nch} channels x 8 "
                       rf"bytes of time series = {gib:.1f} GiB .*more than max_bytes = 8.0 GiB"):
        biobiped.simulate_many([c], 10.0, rate=4e6)
    with pytest.raises(ValueError, match="max_bytes = 1000 bytes"):
        biobiped.simulate_many([c], DUR, rate=500.0, max_bytes=1000)
    assert time.monotonic() - t0 < 1.0
    # The override, and a valid batch unchanged, bit for bit.
    a = biobiped.simulate_many([c], DUR, rate=500.0, threads=1, progress=False)[0]
    b = biobiped.simulate_many([c], DUR, rate=500.0, threads=1, progress=False,
                               max_bytes=2**40)[0]
    assert np.array_equal(a.series["u"], b.series["u"]) and a.energy == b.energy
    with pytest.raises(ValueError, match="max_bytes: expected None or an int >= 1"):
        biobiped.simulate_many([c], DUR, max_bytes=0)


def test_run_caps_of_the_python_api(monkeypatch):
    c = biobiped.experiment(4)
    with pytest.raises(ValueError, match=r"configs: 3 runs, more than max_runs = 2"):
        biobiped.simulate_many([c] * 3, DUR, max_runs=2)
    monkeypatch.setattr(batch, "MAX_RUNS", 2)       # the documented module constant
    with pytest.raises(ValueError, match=r"configs: 3 runs, more than max_runs = 2 .*MAX_RUNS"):
        biobiped.simulate_many([c] * 3, DUR)
    with pytest.raises(ValueError, match=r"grid: 3 x 2: 6 runs, more than max_runs = 2"):
        sweep()
    monkeypatch.undo()
    assert batch.MAX_RUNS == cli_sweep.MAX_RUNS == 100_000
    t0 = time.monotonic()
    big = {"gas.k": np.linspace(1e3, 3e4, 10_000), "gas.attach_x": np.linspace(-.06, -.02, 10_000)}
    with pytest.raises(ValueError, match=r"grid: 10000 x 10000: 100000000 runs, more than "
                                         r"max_runs = 100000"):
        biobiped.sweep_hop(4, big, duration=DUR)
    huge = {"gas.k": np.linspace(1e3, 3e4, 1000), "gas.attach_x": np.linspace(-.06, -.02, 1000),
            "vas.k": np.linspace(1e4, 3e4, 1000), "period": np.linspace(0.5, 1.0, 1000)}
    with pytest.raises(ValueError, match=r"1000000000000 runs, more than max_runs = 100000"):
        biobiped.sweep_hop(4, huge, duration=DUR)
    with pytest.raises(ValueError, match=r"grid: 1000000000000 runs x about \d+ bytes of the "
                       r"sweep's arrays = \d+\.\d TiB .*more than max_bytes = 8.0 GiB"):
        biobiped.sweep_hop(4, huge, duration=DUR, max_runs=10**12)
    assert time.monotonic() - t0 < 2.0


# ---- checkpoints ------------------------------------------------------------------------------

class Evil:
    """A pickle that creates a file when it is loaded."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (open, (self.path, "w"))


def damaged(kind, data, tmp_path):
    if kind == "cut at 50 %":
        return data[:len(data) // 2]
    if kind == "cut at 90 %":
        return data[:len(data) * 9 // 10]
    if kind == "one byte short":
        return data[:-1]
    if kind == "empty":
        return b""
    if kind == "random bytes":
        return np.random.default_rng(19).bytes(len(data))
    if kind == "a pickle":
        return pickle.dumps(Evil(str(tmp_path / "pickle-was-loaded")))
    if kind == "an .npy":
        np.save(tmp_path / "a.npy", np.arange(3.0))
        return (tmp_path / "a.npy").read_bytes()
    if kind == "a zip of text":
        import zipfile
        with zipfile.ZipFile(tmp_path / "t.zip", "w") as z:
            z.writestr("grid_names.npy", "not an array")
        return (tmp_path / "t.zip").read_bytes()
    raise AssertionError(kind)


KINDS = ["cut at 50 %", "cut at 90 %", "one byte short", "empty", "random bytes", "a pickle",
         "an .npy", "a zip of text"]


@pytest.mark.parametrize("kind", KINDS)
def test_damaged_checkpoint_is_refused_naming_the_file(kind, complete, tmp_path, counted):
    ck, data = complete
    ck.write_bytes(damaged(kind, data, tmp_path))
    with pytest.raises(ValueError, match=f"checkpoint: {ck} is unreadable or is not a sweep "
                                         f"checkpoint"):
        sweep(checkpoint=ck, threads=1)
    with pytest.raises(ValueError, match=f"load_sweep: {ck} is unreadable or is not a sweep"):
        batch.load_sweep(ck)
    assert counted == []                                   # refused before any run
    assert not (tmp_path / "pickle-was-loaded").exists()   # a pickle is never loaded


def test_flipped_bytes_are_detected_or_change_nothing(complete, reference, tmp_path):
    """One byte flipped anywhere: the file is refused (ValueError naming it), or the flip hit a
    byte that holds no value (a zip header's date) and the resume equals the sweep. A flip
    inside the saved values is always refused."""
    ck, data = complete
    energy = batch.load_sweep(ck)["energy.leg"].values
    inside = data.find(energy.tobytes())
    assert inside > 0
    refused = 0
    for i in list(range(0, len(data), 53)) + [inside, inside + energy.nbytes - 1]:
        flipped = bytearray(data)
        flipped[i] ^= 0x10
        ck.write_bytes(bytes(flipped))
        try:
            got = sweep(checkpoint=ck, threads=1)
        except ValueError as e:
            assert str(ck) in str(e) and str(e).startswith("checkpoint: ")
            refused += 1
            continue
        assert i not in (inside, inside + energy.nbytes - 1)
        assert_same(got, reference)
        assert got.info["resumed_chunks"] == 3
    assert refused > 0.5 * (len(data) / 53)


def test_edited_values_are_detected(complete, tmp_path):
    """A checkpoint rewritten as a valid .npz with an edited value (or a chunk marked done) no
    longer matches the digest saved with its values, and is not resumed."""
    ck, _ = complete
    with np.load(ck) as z:
        arrays = {k: z[k] for k in z.files}
    assert "values_digest" in arrays
    for edit in ("metric:energy.leg", "chunk_done", "failed", "messages", "no digest"):
        a = {k: v.copy() for k, v in arrays.items()}
        if edit == "metric:energy.leg":
            a[edit][0, 0] *= 1.0 + 1e-12
        elif edit == "chunk_done":
            a[edit][:] = True
            a["metric:duty_factor"][1, 1] = np.nan
        elif edit == "failed":
            a[edit][2, 0] = True
        elif edit == "messages":
            a[edit] = np.full(a[edit].shape, "fine")
        else:
            del a["values_digest"]
        with open(ck, "wb") as f:
            np.savez(f, **a)
        want = "has no digest" if edit == "no digest" else "do not match their digest"
        with pytest.raises(ValueError, match=f"checkpoint: {ck} .*{want}"):
            sweep(checkpoint=ck, threads=1)
        if edit != "no digest":
            with pytest.raises(ValueError, match=f"load_sweep: {ck} .*{want}"):
                batch.load_sweep(ck)


def test_a_file_of_to_npz_is_checked_too(reference, tmp_path):
    reference.to_npz(tmp_path / "s.npz")
    assert_same(batch.load_sweep(tmp_path / "s.npz"), reference)
    with np.load(tmp_path / "s.npz") as z:
        a = {k: z[k] for k in z.files}
    a["flights"][0, 0] += 1
    np.savez(tmp_path / "s.npz", **a)
    with pytest.raises(ValueError, match="do not match their digest"):
        batch.load_sweep(tmp_path / "s.npz")
    with pytest.raises(ValueError, match="load_sweep: .*nowhere.npz is unreadable"):
        batch.load_sweep(tmp_path / "nowhere.npz")


@pytest.mark.parametrize("path, message", [
    ("", "checkpoint: expected a file path, got ''"),
    ("/proc/nonexistent/ck.npz", "checkpoint: cannot write /proc/nonexistent/ck.npz: its "
                                 "folder /proc/nonexistent does not exist"),
    ("{tmp}", "checkpoint: {tmp} is a directory"),
    ("/proc/version", "checkpoint: cannot write /proc/version"),
])
def test_checkpoint_path_checked_before_any_run(path, message, tmp_path, monkeypatch, counted):
    monkeypatch.chdir(tmp_path)
    path, message = path.format(tmp=tmp_path), message.format(tmp=tmp_path)
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        sweep(checkpoint=path, threads=1)
    assert counted == []
    assert os.listdir(tmp_path) == []          # no temporary file left behind
    with pytest.raises(TypeError, match="checkpoint: expected a file path"):
        sweep(checkpoint=3.5)


# ---- Ctrl-C ---------------------------------------------------------------------------------

@pytest.mark.parametrize("how", ["threads", "thread-pool", "process-pool"])
def test_interrupted_sweep_keeps_its_checkpoint_and_resumes(how, tmp_path, reference,
                                                            monkeypatch):
    """KeyboardInterrupt right after the first chunk is stored (raised by the progress bar):
    the checkpoint holds that chunk, and the resume computes only the others and equals the
    uninterrupted sweep, bit for bit."""
    ck = tmp_path / "ck.npz"
    real = batch._Progress.update

    def update(self, done, *a, **k):
        if done > 0:
            raise KeyboardInterrupt
        return real(self, done, *a, **k)
    monkeypatch.setattr(batch._Progress, "update", update)
    pool = {"threads": None, "thread-pool": ThreadPoolExecutor(2),
            "process-pool": ProcessPoolExecutor(2)}[how]
    try:
        with pytest.raises(KeyboardInterrupt):
            sweep(checkpoint=ck, threads=1, executor=pool)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    monkeypatch.setattr(batch._Progress, "update", real)
    saved = batch.load_sweep(ck)
    assert saved.info["resumed_chunks"] == 1
    assert sorted(os.listdir(tmp_path)) == ["ck.npz"]
    resumed = sweep(checkpoint=ck, threads=2)
    assert resumed.info["resumed_chunks"] == 1 and resumed.info["computed_chunks"] == 2
    assert_same(resumed, reference)


def test_interrupt_while_writing_leaves_the_previous_checkpoint(tmp_path, reference,
                                                                monkeypatch):
    """Ctrl-C in the middle of the second checkpoint write: the first one stays, whole, and no
    temporary file is left."""
    ck = tmp_path / "ck.npz"
    real = np.savez
    writes = []

    def savez(f, **arrays):
        writes.append(1)
        if len(writes) == 2:
            f.write(b"PK\x03\x04 half of an archive")
            raise KeyboardInterrupt
        return real(f, **arrays)
    monkeypatch.setattr(np, "savez", savez)
    with pytest.raises(KeyboardInterrupt):
        sweep(checkpoint=ck, threads=1)
    monkeypatch.setattr(np, "savez", real)
    assert sorted(os.listdir(tmp_path)) == ["ck.npz"]
    assert batch.load_sweep(ck).info["resumed_chunks"] == 1
    assert_same(sweep(checkpoint=ck, threads=1), reference)


@pytest.fixture
def slow_chunks(monkeypatch):
    """The second chunk sends Ctrl-C to the main thread and then takes 4 s, or until the sweep
    cancels it (as the C batch's poll does, within 0.1 s); the others run as usual. Returns
    [None, when Ctrl-C was sent, whether the chunk saw the cancellation, None...]."""
    real = batch._sweep_chunk
    seen = []
    main = threading.main_thread().ident

    def chunk(*args):
        if len(seen) != 1:            # the first chunk, and every chunk of the resume
            seen.append(None)
            return real(*args)
        cancel = args[6] if len(args) > 6 else threading.Event()
        time.sleep(0.3)                       # the first chunk is stored by now
        seen.append(time.monotonic())
        signal.pthread_kill(main, signal.SIGINT)
        seen.append(cancel.wait(4.0))
        return real(*args)
    monkeypatch.setattr(batch, "_sweep_chunk", chunk)
    return seen


@pytest.mark.parametrize("how", ["threads", "thread-pool"])
def test_ctrl_c_stops_the_sweep_promptly(how, slow_chunks, tmp_path, reference):
    ck = tmp_path / "ck.npz"
    pool = ThreadPoolExecutor(1) if how == "thread-pool" else None
    try:
        with pytest.raises(KeyboardInterrupt):
            sweep(checkpoint=ck, threads=1, executor=pool)
        stopped = time.monotonic() - slow_chunks[1]
    finally:
        if pool is not None:
            pool.shutdown(wait=True)
    assert stopped < 1.0, f"stopped {stopped:.2f} s after Ctrl-C"
    # The running chunk saw the cancellation, and the checkpoint is the first chunk's.
    t_end = time.monotonic() + 5
    while len(slow_chunks) < 3 and time.monotonic() < t_end:   # pragma: no branch
        time.sleep(0.01)
    assert slow_chunks[2] is True
    assert batch.load_sweep(ck).info["resumed_chunks"] == 1
    assert_same(sweep(checkpoint=ck, threads=1), reference)


def test_a_cancelled_chunk_stops_between_runs():
    """_sweep_chunk stops when its sweep's event is set: at once if set before it starts, and
    at the C batch's next poll (about every 0.1 s) while it runs."""
    cfg = biobiped.experiment(4)
    pts = np.array([[k, -0.04] for k in np.linspace(2e3, 3e4, 300)])
    cancel = threading.Event()
    cancel.set()
    with pytest.raises(batch._Cancelled):
        batch._sweep_chunk(cfg, ("gas.k", "gas.attach_x"), pts, ("energy.leg", "flights"),
                           1.0, 1, cancel)
    cancel.clear()
    threading.Timer(0.2, cancel.set).start()
    t0 = time.monotonic()
    with pytest.raises(batch._Cancelled):
        batch._sweep_chunk(cfg, ("gas.k", "gas.attach_x"), pts, ("energy.leg", "flights"),
                           1.0, 1, cancel)
    assert time.monotonic() - t0 < 1.0


# ---- the command line ------------------------------------------------------------------------

def test_cli_checks_the_checkpoint_before_any_run(tmp_path, capsys, counted):
    assert main(["sweep", "--vary", "gas.k=2e3,8e3", "--duration", "0.2", "--chunk", "1",
                 "--checkpoint", "/proc/nonexistent/ck.npz", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == ("biobiped sweep: --checkpoint: cannot write /proc/nonexistent/ck.npz: its "
                   "folder /proc/nonexistent does not exist\n")
    assert counted == []
    (tmp_path / "bad.npz").write_bytes(b"junk")
    assert main(["sweep", "--vary", "gas.k=2e3,8e3", "--duration", "0.2", "--checkpoint",
                 str(tmp_path / "bad.npz"), "--out", str(tmp_path)]) == 2
    assert "is unreadable or is not a sweep checkpoint" in capsys.readouterr().err


@pytest.mark.parametrize("address, message", [
    ("bogus://x:1", "--scheduler: cannot reach 'bogus://x:1': unknown address scheme 'bogus'"),
    ("", "--scheduler: expected tcp://HOST:PORT or 'local', got ''"),
])
def test_cli_bad_scheduler_is_one_line(address, message, tmp_path, capsys):
    pytest.importorskip("distributed")
    assert main(["sweep", "--vary", "gas.k=2e3", "--scheduler", address,
                 "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_cli_unreachable_scheduler_fails_fast(tmp_path, capsys):
    pytest.importorskip("distributed")
    args = ["sweep", "--vary", "gas.k=2e3", "--scheduler", "tcp://127.0.0.1:1",
            "--out", str(tmp_path)]
    t0 = time.monotonic()
    assert main(args) == 2
    assert time.monotonic() - t0 < 5.0
    err = capsys.readouterr().err
    assert "--scheduler: cannot reach 'tcp://127.0.0.1:1'" in err and "after 3 s" in err
    t0 = time.monotonic()
    assert main(args + ["--scheduler-timeout", "0.5"]) == 2
    assert time.monotonic() - t0 < 2.5
    assert "after 0.5 s" in capsys.readouterr().err
    assert main(args + ["--scheduler-timeout", "0"]) == 2
    assert "--scheduler-timeout: expected seconds > 0" in capsys.readouterr().err


def test_cli_caps_axes_before_generating_them(tmp_path, capsys):
    t0 = time.monotonic()
    assert main(["sweep", "--vary", "gas.k=1:2:10000000000", "--out", str(tmp_path)]) == 2
    assert time.monotonic() - t0 < 2.0
    err = capsys.readouterr().err
    assert "--vary: gas.k=1:2:10000000000 asks for 10000000000 values, more than 100000" in err
    assert len(err.strip().splitlines()) == 1
