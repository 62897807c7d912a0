"""ik, jacobian, the chain form and the Estimator against single calls and the CLI."""

import csv
import json

import numpy as np

import nswrist
from conftest import run_cli


def poses(n, seed=7):
    rng = np.random.default_rng(seed)
    return rng.uniform([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], size=(n, 3))


def test_ik_vectorised_equals_single_calls():
    q = poses(200)
    many = nswrist.ik(q)
    assert many.shape == (200, 2)
    single = np.array([nswrist.ik(row) for row in q])
    assert single.shape == (200, 2)
    assert many.tobytes() == single.tobytes()
    # A list and a non-contiguous view give the same numbers.
    assert nswrist.ik(q.tolist()).tobytes() == many.tobytes()
    wide = np.zeros((200, 6))
    wide[:, ::2] = q
    assert nswrist.ik(wide[:, ::2]).tobytes() == many.tobytes()


def test_ik_and_jacobian_equal_cli(cli):
    for q in poses(3, seed=3):
        p = run_cli(cli, "ik", "--euler", ",".join(repr(float(x)) for x in q), "--json")
        want = json.loads(p.stdout)
        assert nswrist.ik(q).tolist() == want["lengths"]
        n, d, cond = nswrist.jacobian(q)
        assert n.tolist() == want["N"]
        assert np.diag(d).tolist() == want["D"]
        assert float(cond) == want["condition"]


def test_jacobian_vectorised_equals_single_calls():
    q = poses(50)
    n, d, cond = nswrist.jacobian(q)
    assert n.shape == (50, 3, 3) and d.shape == (50, 3, 3) and cond.shape == (50,)
    for k in range(50):
        nk, dk, ck = nswrist.jacobian(q[k])
        assert nk.tobytes() == n[k].tobytes()
        assert dk.tobytes() == d[k].tobytes()
        assert ck.item() == cond[k]
    # D = diag(d1, d2, 1) with the lengths of ik (eq. 9).
    lengths = nswrist.ik(q)
    assert np.array_equal(d[:, 0, 0], lengths[:, 0])
    assert np.array_equal(d[:, 1, 1], lengths[:, 1])
    assert np.all(d[:, 2, 2] == 1.0)


def test_jacobian_against_finite_differences():
    # N ω = D ḋ (eq. 9): the limb rates of a small horizontal rotation about the base
    # x axis, by central differences of ik.
    q = np.array([0.2, -0.1, 0.3])
    n, d, _ = nswrist.jacobian(q)
    h = 1e-6

    def lengths_after(angle):
        c, s = np.cos(angle), np.sin(angle)
        rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        a, b, g = q
        ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
        rxa = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
        ryb = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
        rzg = np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]])
        r = rx @ (rzg @ ryb @ rxa)
        # Back to fixed XYZ angles: R = Rz(γ) Ry(β) Rx(α).
        beta = -np.arcsin(r[2, 0])
        alpha = np.arctan2(r[2, 1], r[2, 2])
        gamma = np.arctan2(r[1, 0], r[0, 0])
        return nswrist.ik([alpha, beta, gamma])

    rates = (lengths_after(h) - lengths_after(-h)) / (2 * h)
    omega = np.array([1.0, 0.0, 0.0])
    want = np.linalg.solve(d, n @ omega)[:2]
    assert np.allclose(rates, want, rtol=1e-6, atol=1e-9)


def test_chain_round_trip():
    q = poses(100)
    z = nswrist.to_chain(q)
    assert np.array_equal(z[:, 1], np.sin(q[:, 1]))
    assert np.array_equal(z[:, [0, 2]], q[:, [0, 2]])
    assert np.allclose(nswrist.from_chain(z), q, atol=1e-15, rtol=0)
    assert nswrist.to_chain(q[0]).shape == (3,)


def robot_record(tmp_path, duration=2.0):
    run = nswrist.simulate("robot-smc", duration=duration)
    t, d1, d2 = run.trace["t"], run.trace["d1"], run.trace["d2"]
    path = tmp_path / "lengths.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "d1", "d2"])
        for row in zip(t, d1, d2):
            w.writerow([repr(float(x)) for x in row])
    initial = np.array([run.trace[k][0] for k in ("alpha", "beta", "gamma")])
    return path, initial, np.column_stack([d1, d2])


def test_estimator_track_equals_cli_fk(cli, tmp_path):
    path, initial, readings = robot_record(tmp_path)
    for method in ("magnus", "screw"):
        out = tmp_path / f"fk-{method}.csv"
        run_cli(
            cli, "fk", "--initial", ",".join(repr(float(x)) for x in initial),
            "--lengths", str(path), "--method", method, "--out", str(out),
        )
        with open(out, newline="") as f:
            rows = list(csv.reader(f))[1:]
        want = np.array([[float(x) for x in r[1:]] for r in rows])
        est = nswrist.Estimator(initial, method=method)
        got = est.track(readings[1:])
        assert got.shape == (len(readings) - 1, 3)
        assert np.array_equal(want[0], initial)
        assert got.tobytes() == want[1:].tobytes()
        assert est.method == method


def test_update_equals_track(tmp_path):
    _, initial, readings = robot_record(tmp_path, duration=0.2)
    a = nswrist.Estimator(initial)
    b = nswrist.Estimator(initial)
    tracked = a.track(readings[1:])
    stepped = np.array([b.update(r) for r in readings[1:]])
    assert tracked.tobytes() == stepped.tobytes()
    assert b.euler.tobytes() == tracked[-1].tobytes()


def test_geometry_default_and_file(tmp_path):
    g = nswrist.Geometry.default()
    assert g.base_joints.shape == (2, 3) and g.platform_joints.shape == (2, 3)
    assert g.length_offsets.tolist() == [0.0, 0.0]
    path = tmp_path / "g.toml"
    path.write_text(g.to_toml())
    h = nswrist.Geometry.from_toml(path)
    assert h == g
    q = poses(10)
    assert nswrist.ik(q, geometry=h).tobytes() == nswrist.ik(q).tobytes()
