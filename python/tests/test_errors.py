"""Bad arrays and bad options raise clear exceptions; the progress callback
cancels; Ctrl-C interrupts a run; the GIL is released while meshing."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import vtm
from conftest import icosphere

V, F = icosphere(2)


@pytest.mark.parametrize("v,f,words", [
    (V[:, :2], F, "V must be an (n, 3) array"),
    (V, F[:, :2], "F must be an (m, 3) array"),
    (V[0], F, "V must be an (n, 3) array"),
    (V, F.astype(float), "F must hold integers"),
    (np.array([["a", "b", "c"]]), F, "V must hold real numbers"),
])
def test_wrong_shape_or_dtype(v, f, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)")):
        vtm.tetrahedralize(v, f)


def test_nan_and_index_out_of_range():
    bad = V.copy()
    bad[7, 2] = np.nan
    with pytest.raises(ValueError, match=r"V\[7, 2\] is not a finite number"):
        vtm.tetrahedralize(bad, F)
    for value in (len(V), -1):
        f = F.copy()
        f[4, 1] = value
        with pytest.raises(ValueError, match=r"F\[4, 1\] = %d is out of range" % value):
            vtm.tetrahedralize(V, f)
    with pytest.raises(ValueError, match="tets"):
        vtm.quality(V, np.array([[0, 1, 2, len(V)]]))


def test_what_vtm_refuses_is_a_vtm_error():
    with pytest.raises(vtm.Error) as e:
        vtm.tetrahedralize(V, F[:-1])  # an open surface
    assert e.value.code == 65 and "open boundary" in str(e.value)
    with pytest.raises(vtm.Error) as e:
        vtm.tetrahedralize(V, F, gradation=-1)
    assert e.value.code == 64
    assert issubclass(vtm.Error, Exception)


def test_bad_options():
    with pytest.raises(TypeError, match="unexpected keyword argument 'bogus'"):
        vtm.tetrahedralize(V, F, bogus=1)
    with pytest.raises(TypeError, match="vertices must be an integer"):
        vtm.tetrahedralize(V, F, vertices=100.5)
    with pytest.raises(ValueError, match="vertices must be in"):
        vtm.tetrahedralize(V, F, vertices=-5)
    with pytest.raises(TypeError, match="improvement must be True or False"):
        vtm.tetrahedralize(V, F, improvement=1)
    with pytest.raises(ValueError, match="refinement must be"):
        vtm.tetrahedralize(V, F, refinement="sometimes")
    with pytest.raises(TypeError, match="callables"):
        vtm.tetrahedralize(V, F, progress=3)


def test_cancel_through_the_callback():
    seen = []

    def progress(phase, it, n):
        seen.append((phase, it, n))
        return phase != "optimise" or it < 3

    with pytest.raises(vtm.Error) as e:
        vtm.tetrahedralize(V, F, vertices=800, progress=progress)
    assert e.value.code == 75
    assert seen[-1][0] == "optimise" and seen[-1][1] == 3


def test_an_exception_in_a_callback_is_raised_again():
    def progress(phase, it, n):
        if phase == "sampling":
            raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        vtm.tetrahedralize(V, F, vertices=500, progress=progress)

    def sizing(x, y, z):
        raise ZeroDivisionError("in sizing")

    with pytest.raises(ZeroDivisionError, match="in sizing"):
        vtm.tetrahedralize(V, F, vertices=500, sizing=sizing)


def test_a_budget_beyond_the_memory_is_refused_at_once():
    start = time.time()
    with pytest.raises(vtm.Error) as e:
        vtm.tetrahedralize(V, F, vertices=10**9)
    assert e.value.code == 64 and "GB" in str(e.value)
    with pytest.raises(vtm.Error) as e:
        vtm.tetrahedralize(V, F, vertices=5000, max_memory_bytes=10**6)
    assert e.value.code == 64
    assert time.time() - start < 5


def interrupt_child(body, ready, wait):
    """Runs `body` (Python code meshing with vtm, which prints `ready` when
    it is under way) in a child process, sends SIGINT `wait` seconds after
    that line, and returns the child's last output and the seconds from the
    signal to the child's end."""
    script = "import sys\nsys.path[:0] = %r\nimport vtm\nfrom conftest import icosphere\n" % (
        [os.path.dirname(__file__)] + sys.path) + textwrap.dedent(body) + textwrap.dedent("""
        try:
            run()
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
    """)
    # SIGINT back to its default in the child: a harness started in the
    # background by a shell without job control ignores it, and Python only
    # installs its KeyboardInterrupt handler where SIGINT is not ignored.
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert child.stdout.readline().strip() == ready
    time.sleep(wait)
    sent = time.time()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=120)
    return out.strip(), time.time() - sent


def test_ctrl_c_interrupts_a_run_in_any_phase():
    # No callback: the library's polls (every 20 ms) carry the signal,
    # wherever the run is 1.5 s after it started.
    out, seconds = interrupt_child("""
        def run():
            V, F = icosphere(3)
            print("start", flush=True)
            vtm.tetrahedralize(V, F, vertices=200000, threads=1)
    """, "start", 1.5)
    assert out == "interrupted" and seconds < 3.0


def test_ctrl_c_interrupts_a_run():
    # SIGINT once the optimisation of a minute's work runs (a callback
    # tells when) ends it with KeyboardInterrupt within seconds.
    out, seconds = interrupt_child("""
        def progress(phase, it, n):
            if phase == "optimise" and it == 1:
                print("optimising", flush=True)

        def run():
            vtm.tetrahedralize(*icosphere(3), vertices=40000, iterations=200,
                               threads=1, progress=progress)
    """, "optimising", 0)
    assert out == "interrupted" and seconds < 5.0


def test_the_gil_is_released_while_meshing():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.time())
            time.sleep(0.001)

    other = threading.Thread(target=count)
    other.start()
    start = time.time()
    try:
        vtm.tetrahedralize(*icosphere(3), vertices=6000, threads=1)
    finally:
        end = time.time()
        done.set()
        other.join()
    # The other thread kept running through the mesh: ticks all along, none
    # more than 0.25 s apart (a held GIL would stop it for the whole run).
    assert end - start > 0.5
    during = [start] + [t for t in ticks if start < t < end] + [end]
    assert len(during) > 100
    assert np.diff(during).max() < 0.25
