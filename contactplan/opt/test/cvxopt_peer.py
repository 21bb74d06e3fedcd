#!/usr/bin/python3
"""Peer solver for contactplan's conic solver: solves problems in the JSON format of
docs/conic-format.md with CVXOPT and writes one result per problem.

    /usr/bin/python3 cvxopt_peer.py [--tol T] [--repeat R] [--known-feasible] OUT.json PROBLEM.json...

OUT.json maps each problem file's stem to {"status", "primal_objective", "dual_objective",
"iterations", "tol", "time_s"}. `status` uses contactplan's names: "solved", "primal_infeasible",
"dual_infeasible" or "unknown". `time_s` is the median wall time of R solves (CVXOPT calls only: no
file reading or conversion). --tol T sets CVXOPT's abstol, reltol and feastol (default 1e-9); when
CVXOPT cannot certify a status at T (it stops with 'unknown' or fails on an ill-conditioned KKT
system), the solve is repeated at 1e-8 and then 1e-7, and `tol` says which one answered.
--known-feasible skips the QP status problems below (for benchmarks of problems that are feasible
and bounded by construction), so that only coneqp is timed. Needs Debian's python3-cvxopt: run it
with /usr/bin/python3.

The mapping to CVXOPT's form (G x + s = h, A x = b, s in R+ x Q x S):
  - zero-cone rows become the equalities A x = b;
  - a rotated cone (t1, t2, u), 2 t1 t2 >= |u|^2, t1, t2 >= 0, becomes the Lorentz cone
    ((t1 + t2)/sqrt2, (t1 - t2)/sqrt2, u) by that orthogonal change of rows;
  - a PSD cone in svec order (lower triangle by columns, off-diagonals times sqrt2) becomes CVXOPT's
    column-major p x p block with the lower triangle filled (off-diagonals divided by sqrt2).

CVXOPT's coneqp (used when P != 0) does not detect infeasibility, so for a QP the status is decided
by two conelp problems first: feasibility (minimize 0 over the constraints) and boundedness
(minimize c'd over recession directions d with P d = 0, A_eq d = 0, G d in -K and c'd >= -1: the QP
is unbounded below iff that minimum is -1).
"""

import json
import math
import os
import statistics
import sys
import time

import numpy
from cvxopt import matrix, solvers, spmatrix

SQRT2 = math.sqrt(2.0)


def load(path):
    with open(path) as f:
        doc = json.load(f)
    c = numpy.array(doc["c"], dtype=float)
    b = numpy.array(doc["b"], dtype=float)
    n, m = len(c), len(b)
    a = numpy.zeros((m, n))
    for i, j, v in zip(doc["A"]["rows"], doc["A"]["cols"], doc["A"]["values"]):
        a[i, j] += v
    p = numpy.zeros((n, n))
    if "P" in doc:
        for i, j, v in zip(doc["P"]["rows"], doc["P"]["cols"], doc["P"]["values"]):
            p[i, j] += v
            if i != j:
                p[j, i] += v
    cones = doc["cones"]
    return p, c, a, b, {
        "zero": cones.get("zero", 0),
        "nonnegative": cones.get("nonnegative", 0),
        "second_order": cones.get("second_order", []),
        "rotated": cones.get("rotated", []),
        "psd": cones.get("psd", []),
    }


def to_cvxopt_rows(a, b, cones):
    """Returns (A_eq, b_eq, G, h, dims) as numpy arrays for the rows of `a`, `b`."""
    z = cones["zero"]
    a_eq, b_eq = a[:z], b[:z]
    g_rows, h_rows = [], []
    row = z
    l = cones["nonnegative"]
    g_rows.append(a[row:row + l])
    h_rows.append(b[row:row + l])
    row += l
    q_dims = []
    for k in cones["second_order"]:
        g_rows.append(a[row:row + k])
        h_rows.append(b[row:row + k])
        q_dims.append(k)
        row += k
    for k in cones["rotated"]:
        t = numpy.eye(k)
        t[0, 0], t[0, 1], t[1, 0], t[1, 1] = 1 / SQRT2, 1 / SQRT2, 1 / SQRT2, -1 / SQRT2
        g_rows.append(t @ a[row:row + k])
        h_rows.append(t @ b[row:row + k])
        q_dims.append(k)
        row += k
    s_dims = []
    for p in cones["psd"]:
        gs = numpy.zeros((p * p, a.shape[1]))
        hs = numpy.zeros(p * p)
        for j in range(p):
            for i in range(j, p):
                scale = 1.0 if i == j else 1.0 / SQRT2
                gs[j * p + i] = scale * a[row]
                hs[j * p + i] = scale * b[row]
                row += 1
        g_rows.append(gs)
        h_rows.append(hs)
        s_dims.append(p)
    assert row == a.shape[0], "cones do not cover the rows"
    dims = {"l": l, "q": q_dims, "s": s_dims}
    return a_eq, b_eq, numpy.vstack(g_rows), numpy.concatenate(h_rows), dims


def dense(v):
    return matrix(numpy.asarray(v, dtype=float).reshape(-1, 1))


def sparse(x):
    rows, cols = numpy.nonzero(x)
    return spmatrix(x[rows, cols].tolist(), rows.tolist(), cols.tolist(), x.shape)


def ladder(call, tols):
    """Runs call(options) at each tolerance in turn until CVXOPT certifies a status other than
    'unknown' (it stops with 'unknown', or raises, when its KKT systems become too ill-conditioned
    for the accuracy asked). Returns (solution dict or None, tolerance used)."""
    sol = None
    for tol in tols:
        options = {"show_progress": False, "abstol": tol, "reltol": tol, "feastol": tol,
                   "maxiters": 200}
        try:
            sol = call(options)
        except (ValueError, ArithmeticError):
            continue
        if sol["status"] != "unknown":
            return sol, tol
    return sol, tols[-1]


def conelp(c, a_eq, b_eq, g, h, dims, tols):
    kwargs = {}
    if a_eq.shape[0] > 0:
        kwargs.update(A=sparse(a_eq), b=dense(b_eq))
    return ladder(lambda options: solvers.conelp(dense(c), sparse(g), dense(h), dims,
                                                 options=options, **kwargs), tols)


STATUS = {"optimal": "solved", "primal infeasible": "primal_infeasible",
          "dual infeasible": "dual_infeasible", "unknown": "unknown"}


def qp_status(p, c, a_eq, b_eq, g, h, dims, tols):
    """'primal_infeasible', 'dual_infeasible', 'unknown' or None (feasible and bounded) for a QP."""
    n = len(c)
    feasibility, _ = conelp(numpy.zeros(n), a_eq, b_eq, g, h, dims, tols)
    if feasibility is None or feasibility["status"] == "unknown":
        return "unknown"
    if feasibility["status"] == "primal infeasible":
        return "primal_infeasible"
    w, v = numpy.linalg.eigh(p)
    range_p = v[:, w > 1e-9 * max(1.0, w.max())].T
    eq = numpy.vstack([a_eq, range_p])
    # One extra nonnegative row, -c'd <= 1, bounds the recession problem.
    g_rec = numpy.vstack([-c.reshape(1, -1), g])
    dims_rec = {"l": dims["l"] + 1, "q": dims["q"], "s": dims["s"]}
    h_rec = numpy.zeros(g_rec.shape[0])
    h_rec[0] = 1.0
    recession, _ = conelp(c, eq, numpy.zeros(eq.shape[0]), g_rec, h_rec, dims_rec, tols)
    if recession is None or recession["status"] != "optimal":
        return "unknown"
    return "dual_infeasible" if recession["primal objective"] < -0.5 else None


def solve(problem, tols, known_feasible):
    """Returns (CVXOPT's solution dict or None, status, tolerance of the final solve)."""
    p, c, a_eq, b_eq, g, h, dims = problem
    if not p.any():
        sol, tol = conelp(c, a_eq, b_eq, g, h, dims, tols)
        return sol, STATUS[sol["status"]] if sol else "unknown", tol
    if not known_feasible:
        status = qp_status(p, c, a_eq, b_eq, g, h, dims, tols)
        if status is not None:
            return None, status, None
    kwargs = {}
    if a_eq.shape[0] > 0:
        kwargs.update(A=sparse(a_eq), b=dense(b_eq))
    sol, tol = ladder(lambda options: solvers.coneqp(sparse(p), dense(c), sparse(g), dense(h),
                                                     dims, options=options, **kwargs), tols)
    return sol, STATUS[sol["status"]] if sol else "unknown", tol


def main(argv):
    tol, repeat, known_feasible = 1e-9, 1, False
    args = argv[1:]
    while args and args[0].startswith("--"):
        if args[0] == "--tol":
            tol = float(args[1])
            args = args[2:]
        elif args[0] == "--repeat":
            repeat = int(args[1])
            args = args[2:]
        elif args[0] == "--known-feasible":
            known_feasible = True
            args = args[1:]
        else:
            sys.exit("cvxopt_peer.py: unknown option " + args[0])
    if len(args) < 1:
        sys.exit(__doc__)
    out_path, paths = args[0], args[1:]
    tols = [t for t in (1e-9, 1e-8, 1e-7) if t >= tol] or [tol]
    results = {}
    for path in paths:
        p, c, a, b, cones = load(path)
        problem = (p, c) + to_cvxopt_rows(a, b, cones)
        times = []
        for _ in range(repeat):
            start = time.perf_counter()
            sol, status, used_tol = solve(problem, tols, known_feasible)
            times.append(time.perf_counter() - start)
        result = {"status": status, "time_s": statistics.median(times)}
        if sol is not None:
            result.update(primal_objective=sol["primal objective"],
                          dual_objective=sol["dual objective"], iterations=sol["iterations"],
                          tol=used_tol)
        results[os.path.splitext(os.path.basename(path))[0]] = result
    with open(out_path, "w") as f:
        json.dump(results, f, indent=1)


if __name__ == "__main__":
    main(sys.argv)
