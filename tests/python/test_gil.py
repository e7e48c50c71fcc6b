"""Simulator.run() and studies release the GIL: a Python thread makes progress meanwhile."""

import threading
import time

import cdpr
from conftest import short_helix


class Counter(threading.Thread):
    def __init__(self):
        super().__init__(daemon=True)
        self.count = 0
        self.stop = False

    def run(self):
        while not self.stop:
            self.count += 1


def progress_during(work):
    c = Counter()
    c.start()
    time.sleep(0.05)
    before = c.count
    t0 = time.perf_counter()
    work()
    elapsed = time.perf_counter() - t0
    after = c.count
    c.stop = True
    c.join()
    return after - before, elapsed


def test_run_releases_the_gil():
    sc = cdpr.scenario(short_helix("integrated", t_end_s=1.0))
    sim = cdpr.Simulator(sc)
    n, elapsed = progress_during(sim.run)
    assert elapsed > 0.05
    # Holding the GIL, the counter would advance only at the interpreter's switch interval
    # (5 ms) before run() started; released, it counts all along (millions per second).
    assert n > 10000, (n, elapsed)


def test_study_releases_the_gil(tmp_path):
    spec = {"name": "gil", "base": short_helix("integrated", t_end_s=0.3),
            "axes": [{"path": "controller.type", "values": ["idc", "integrated"]}]}
    n, elapsed = progress_during(lambda: cdpr.study.run(spec, out=str(tmp_path / "o"), threads=1))
    assert n > 10000, (n, elapsed)


def test_cancel_from_another_thread():
    sc = cdpr.scenario(short_helix("integrated", t_end_s=4.5))
    sim = cdpr.Simulator(sc)
    threading.Timer(0.05, sim.cancel).start()
    res = sim.run()
    assert sim.status == "cancelled"
    assert res.metrics["simulated_s"] < 4.5


def test_other_calls_refused_while_running():
    sc = cdpr.scenario(short_helix("integrated", t_end_s=4.5))
    sim = cdpr.Simulator(sc)
    errors = []

    def poke():
        time.sleep(0.05)
        try:
            sim.step()
        except RuntimeError as e:
            errors.append(str(e))
        sim.cancel()

    t = threading.Thread(target=poke)
    t.start()
    sim.run()
    t.join()
    assert errors and "in progress" in errors[0]
