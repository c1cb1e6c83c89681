"""Ctrl-C stops solves that run in the calling thread (below THREAD_MIN_SIZE points), issue 16.

The cases: isotropic sweeps through a serpentine maze, Riemannian sweeps on a strongly
anisotropic rotating field, mesh sweeps through a serpentine mesh, one scale of the
native vesselness filter (which always runs in the calling thread), and farthest-point
sampling of a rotating field (its whole loop is one core call).

Each case runs in a child interpreter: a slow solve smaller than THREAD_MIN_SIZE starts, the child
sends itself SIGINT 0.3 s after the core call began, and the KeyboardInterrupt must arrive within
2 s of the signal (a latency bound on a process; the core polls every 100 ms). The objects the
user holds must come out unchanged: the same bounded solve before and after the interruption
gives the same distances, bit for bit.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap

import pytest

from geodesia._solve import THREAD_MIN_SIZE

CHILD = textwrap.dedent(
    """
    import json, os, signal, sys, threading, time
    import numpy as np
    import geodesia
    from geodesia import RiemannianMetric, TriMesh, _core
    from geodesia.metrics import vesselness_filter

    def serpentine(n):  # walls every other row, one gap at alternate ends: ~n/2 corridors
        mask = np.ones((n, n), bool)
        for k, r in enumerate(range(1, n - 1, 2)):
            mask[r, :] = False
            mask[r, 0 if k % 2 else n - 1] = True
        return mask

    def rotating(n, kappa):
        g = np.indices((n, n), dtype=float) / (n - 1)
        th = 2 * np.pi * g[0] + np.pi * g[1]
        v = np.stack([np.cos(th), np.sin(th)], -1)
        return (kappa**2 - 1) * v[..., :, None] * v[..., None, :] + np.eye(2)

    def serpentine_mesh(n):  # the n x n grid's cells in even rows, and one per odd row at alternate ends
        t = np.linspace(-1, 1, n)
        y, x = np.meshgrid(t, t, indexing="ij")
        pts = np.stack([x.ravel(), y.ravel(), np.zeros(n * n)], axis=1)
        i = np.arange(n * n).reshape(n, n)
        row, col = np.indices((n - 1, n - 1))
        gap = np.where((row // 2) % 2 == 0, n - 2, 0)
        keep = ((row % 2 == 0) | (col == gap)).ravel()
        a, b, c, d = (v.ravel()[keep] for v in (i[:-1, :-1], i[:-1, 1:], i[1:, :-1], i[1:, 1:]))
        return TriMesh(pts, np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]))

    sent = []

    def sigint_after_core_start(name):  # the real core call, SIGINT 0.3 s after it begins
        real = getattr(_core, name)
        def call(**kw):
            def fire():
                time.sleep(0.3)
                sent.append(time.perf_counter())
                os.kill(os.getpid(), signal.SIGINT)
            threading.Thread(target=fire, daemon=True).start()
            return real(**kw)
        setattr(_core, name, call)
        return real

    case = sys.argv[1]
    sweeps = dict(method="iterative", tol=0.0, max_sweeps=2**30)
    if case == "grid_iterative":
        n = 1000
        cost, mask = np.ones((n, n)), serpentine(n)
        held = [cost, mask]
        solve = lambda **kw: geodesia.march(cost, [[0, 0]], mask=mask, **kw)
        core = "march_isotropic"
    elif case == "riemann_iterative":
        metric = RiemannianMetric(rotating(600, 20.0))
        held = [metric.tensors]
        solve = lambda **kw: geodesia.march(metric, [[0, 0]], order=1, **kw)
        core = "march_riemann"
    elif case == "mesh_iterative":
        mesh = serpentine_mesh(300)
        held = [mesh.vertices, mesh.faces]
        solve = lambda **kw: geodesia.march(mesh, [0], **kw)
        core = "march_mesh"
    if case == "riemann_fps":  # farthest points of a 700^2 anisotropic field, the whole loop in one core call
        from geodesia.grid.riemann_fps import riemann_fps
        metric = RiemannianMetric(rotating(700, 5.0))
        start = np.array([[0, 0]])
        f0 = geodesia.march(metric, start.astype(float), labels=True)
        held = [metric.tensors, f0.distance, f0.labels]
        slow = lambda: riemann_fps(metric, f0.distance, f0.labels, start, 100_000)
        quick = lambda: riemann_fps(metric, f0.distance, f0.labels, start, 5)[1]
        core = "fps_riemann"
    elif case == "vesselness":  # one scale of a 224^3 volume: a single core call of about a second
        image = np.random.default_rng(0).random((224, 224, 224)).astype(np.float32)
        held = [image]
        slow = lambda: vesselness_filter(image, [10.0])
        quick = lambda: vesselness_filter(image[:24, :24, :24], [1.0]).response
        core = "vesselness_scale"
    else:
        slow = lambda: solve(**sweeps)
        quick = lambda: solve(max_distance=0.05).distance
    copies = [np.copy(a) for a in held]
    before = quick()
    real = sigint_after_core_start(core)
    out = {"size": int(before.size)}
    try:
        slow()
        out["finished"] = True
    except KeyboardInterrupt:
        out["latency"] = time.perf_counter() - sent[0]
    setattr(_core, core, real)
    out["held_unchanged"] = all(np.array_equal(a, c) for a, c in zip(held, copies))
    out["same_after"] = bool(np.array_equal(quick(), before))
    print(json.dumps(out))
    if len(sys.argv) > 2:  # uncaught this time: the interpreter exits as killed by SIGINT
        real = sigint_after_core_start(core)
        slow()
    """
)


def run_child(case: str, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", CHILD, case, *extra], check=False, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("case", ["grid_iterative", "riemann_iterative", "mesh_iterative", "vesselness", "riemann_fps"])
def test_ctrl_c_stops_a_small_solve_in_the_calling_thread(case):
    proc = run_child(case)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.splitlines()[-1])
    if case != "vesselness":
        assert out["size"] < THREAD_MIN_SIZE  # the calling-thread path, not the worker thread
    assert "finished" not in out, "the solve ended before the signal: make it slower"
    assert out["latency"] < 2.0
    assert out["held_unchanged"] and out["same_after"]


def test_uncaught_ctrl_c_exits_like_python():
    proc = run_child("grid_iterative", "uncaught")
    assert proc.returncode == -signal.SIGINT, proc.stderr
    assert proc.stderr.rstrip().endswith("KeyboardInterrupt")
    assert json.loads(proc.stdout.splitlines()[-1])["latency"] < 2.0


def test_ctrl_c_while_the_cli_imports_is_an_interruption_not_a_traceback():
    """A SIGINT during the command line's imports (~0.4 s of them) exits 130 with one line:
    here the import of geodesia.cli.app raises KeyboardInterrupt, as Python does then."""
    code = textwrap.dedent(
        """
        import sys
        class Interrupt:
            def find_spec(self, name, path=None, target=None):
                if name == "geodesia.cli.app":
                    raise KeyboardInterrupt
        sys.meta_path.insert(0, Interrupt())
        from geodesia.cli import main
        sys.exit(main(["--version"]))
        """
    )
    r = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120)
    assert r.returncode == 130
    assert r.stderr.strip() == "geodesia: interrupted"
