"""The assessment's passages on a real local Ray cluster (vbi.cluster): the same numbers as the
single-process assessment, bit for bit; a worker killed with SIGKILL mid-run, its task retried by
Ray, the result unchanged; progress reported while running."""
import os
import signal
import threading
import time

import pytest
import ray

import vbi
import vbi.cluster as vc


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def processes():
    """(pid, command line) of this machine's processes (Ray titles a worker running a task
    `ray::<function>`)."""
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/cmdline", "rb") as f:
                    yield int(d), f.read().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                pass


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    """The single-process assessment (no Ray, no cache)."""
    return vbi.assess("2d", mix="heavy", seed_rules=True, workdir=str(tmp_path_factory.mktemp("single")))


def test_the_cluster_gives_the_single_process_numbers_and_reports_progress(cluster, single, tmp_path):
    seen = []
    a, _ = vc.assess("2d", mix="heavy", cache=str(tmp_path / "cache"), seed_rules=True,
                     progress=lambda done, total: seen.append((done, total)))
    items = vc.plan("2d", mix="heavy")
    assert len(items) == 4 * (1 + len(vbi.planned_speeds(0.05)))
    # every task reported, in order, while running
    assert seen == [(k, seen[-1][1]) for k in range(1, seen[-1][1] + 1)] and seen[-1][1] == -(-len(items) // 4)
    assert a.results() == single.results() and a.bands() == single.bands()
    # the driver found every passage in the cache: the cluster's work is the assessment's
    assert len(list((tmp_path / "cache").glob("*.bin"))) >= len(items)


def test_a_worker_killed_mid_run_is_retried_and_changes_nothing(cluster, single, tmp_path):
    killed = []

    def killer():
        t0 = time.time()
        while not killed and time.time() - t0 < 60:
            for pid, cmd in processes():
                if "ray::run_items" in cmd:
                    time.sleep(0.2)
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return
            time.sleep(0.02)

    th = threading.Thread(target=killer)
    th.start()
    items = vc.plan("2d", mix="heavy")
    n = vc.run(items, str(tmp_path / "cache"), batch=2)
    th.join()
    assert killed, "a worker was killed while it ran a task"
    assert n == len(items), "every item done, the killed task's by its retry"
    a = vbi.assess("2d", mix="heavy", seed_rules=True, cache=str(tmp_path / "cache"), workdir=str(tmp_path / "w"))
    assert a.results() == single.results()
