"""Per-call timings of the peers (SLICOT via slycot, scipy, python-control) on problem files
written by `cargo xtask peers` (target/peers/problems/*.json), by the method of
../shared/peers/README.md, "Timing a robctl routine against its peer, fairly":

* BLAS single-threaded: OMP/OPENBLAS/MKL_NUM_THREADS=1 are set before numpy is imported
  (the parent sets them too); threadpoolctl reports what every loaded BLAS uses;
* inputs are prepared outside the timed region; only the call is inside perf_counter();
* one warm-up call, then at least 3 calls and at least PEERS_BUDGET seconds (default 1) of
  calls; the median and the minimum are reported (calls over 5*budget: 3 calls; a warm-up
  call over 20 s: 1 timed call).

Besides the timing, each record carries a "result" computed OUTSIDE the timed region from
the peer's answer: residuals, leading Hankel singular values, the H-infinity norm of the
reduction error, and for hinfsyn the closed loop built here from the returned controller
(its poles and its norm by AB13DD), because SB10AD's reported gamma is not always achieved.

Usage: python time_peers.py PROBLEM.json...   (one JSON line per (problem, peer) on stdout)
"""

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
import scipy.signal  # noqa: E402
import slycot  # noqa: E402
import control  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import slicot_ctypes  # noqa: E402

try:
    import threadpoolctl  # noqa: E402
except ImportError:  # pragma: no cover
    threadpoolctl = None

# slycot 0.7 warns that sb03md keeps the pre-5.7 SLICOT signature; the call is right as used.
warnings.filterwarnings("ignore", message="sb03md uses a call signature")
# AB09AD asked for nr = n lowers nr to the minimal order and says so (IWARN = 1): expected.
warnings.filterwarnings("ignore", category=UserWarning, module="slycot")

BUDGET = float(os.environ.get("PEERS_BUDGET", "1.0"))
SLOW_CALL_S = 20.0


def blas_threads():
    if threadpoolctl is None:
        return "threadpoolctl missing"
    info = threadpoolctl.threadpool_info()
    return sorted({int(i.get("num_threads", -1)) for i in info})


def time_calls(f):
    """Median and minimum per call (seconds) and the number of timed calls."""
    t_warm = time.perf_counter()
    f()  # warm-up
    # A call longer than SLOW_CALL_S is timed once more only (as on the Rust side).
    min_calls = 1 if time.perf_counter() - t_warm > SLOW_CALL_S else 3
    times = []
    t_start = time.perf_counter()
    while len(times) < min_calls or time.perf_counter() - t_start < BUDGET:
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
        if (len(times) >= min_calls and sum(times) > 5.0 * BUDGET) or len(times) >= 1_000_000:
            break
    times.sort()
    return times[len(times) // 2], times[0], len(times)


def F(x):
    return np.asfortranarray(np.array(x, dtype=float))


def hinf_norm(a, b, c, d):
    """L-infinity norm by SLICOT AB13DD (tol 1e-10)."""
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    if n == 0:
        return float(np.linalg.norm(d, 2))
    return float(slycot.ab13dd("C", "I", "N", "D", n, m, p, F(a), F(np.eye(n)), F(b), F(c), F(d), 1e-10)[0])


def error_norm(p, ar, br, cr, dr):
    """||G - Gr||_inf of a reduced model (AB13DD on the error system)."""
    a, b, c, d = (np.array(p[k]) for k in ("A", "B", "C", "D"))
    nr = ar.shape[0]
    ae = scipy.linalg.block_diag(a, ar[:nr, :nr])
    be = np.vstack([b, br[:nr, :]])
    ce = np.hstack([c, -cr[:, :nr]])
    return hinf_norm(ae, be, ce, d - dr)


def closed_loop(p, ak, bk, ck, dk):
    """F_l(P, K) built here from the plant and the returned controller (u = K y)."""
    a, b, c, d = (np.array(p[k]) for k in ("A", "B", "C", "D"))
    ncon, nmeas = p["ncon"], p["nmeas"]
    nw, nz = b.shape[1] - ncon, c.shape[0] - nmeas
    b1, b2, c1, c2 = b[:, :nw], b[:, nw:], c[:nz, :], c[nz:, :]
    d11, d12, d21, d22 = d[:nz, :nw], d[:nz, nw:], d[nz:, :nw], d[nz:, nw:]
    s = np.linalg.inv(np.eye(nmeas) - d22 @ dk)
    cu = ck + dk @ s @ d22 @ ck  # u = Dk S C2 x + cu xk + Dk S D21 w
    acl = np.block([[a + b2 @ dk @ s @ c2, b2 @ cu], [bk @ s @ c2, ak + bk @ s @ d22 @ ck]])
    bcl = np.vstack([b1 + b2 @ dk @ s @ d21, bk @ s @ d21])
    ccl = np.hstack([c1 + d12 @ dk @ s @ c2, d12 @ cu])
    dcl = d11 + d12 @ dk @ s @ d21
    return acl, bcl, ccl, dcl


def summarize(p, name, result):
    """What the peer returned, checked outside the timed region, so that a wrong convention
    (sign, transpose) or a wrong answer shows up instead of timing a different problem."""
    r = p["routine"]
    try:
        if r in ("lyap", "dlyap"):
            x = result[0] / result[1] if name.startswith("slycot") else result
            a, q = np.array(p["A"]), np.array(p["Q"])
            if r == "lyap":
                res = np.linalg.norm(a @ x + x @ a.T + q) / (2 * np.linalg.norm(a @ x) + np.linalg.norm(q))
            else:
                axa = a @ x @ a.T
                res = np.linalg.norm(axa - x + q) / (np.linalg.norm(axa) + np.linalg.norm(x) + np.linalg.norm(q))
            return {"residual_rel": float(res)}
        if r in ("care", "dare"):
            x = result[0] if name.startswith("slycot") else result
            a, b, q, rr = (np.array(p[k]) for k in ("A", "B", "Q", "R"))
            if r == "care":
                t = x @ b @ np.linalg.solve(rr, b.T @ x)
                res = np.linalg.norm(a.T @ x + x @ a - t + q) / (
                    np.linalg.norm(a.T @ x) + np.linalg.norm(x @ a) + np.linalg.norm(t) + np.linalg.norm(q))
                k = np.linalg.solve(rr, b.T @ x)
                stable = float(np.max(np.linalg.eigvals(a - b @ k).real))
            else:
                axa = a.T @ x @ a
                g = a.T @ x @ b
                t = g @ np.linalg.solve(rr + b.T @ x @ b, g.T)
                res = np.linalg.norm(axa - x - t + q) / (
                    np.linalg.norm(axa) + np.linalg.norm(x) + np.linalg.norm(t) + np.linalg.norm(q))
                k = np.linalg.solve(rr + b.T @ x @ b, b.T @ x @ a)
                stable = float(np.max(np.abs(np.linalg.eigvals(a - b @ k))))
            return {"residual_rel": float(res), "cl_stability": stable}
        if r == "hinfnorm":
            return {"norm": float(result[0])}
        if r == "h2norm":
            return {"norm": float(result)}
        if r == "hinfsyn":
            gamma, ak, bk, ck, dk = result[:5]
            acl, bcl, ccl, dcl = closed_loop(p, ak, bk, ck, dk)
            return {"gamma": float(gamma), "cl_norm": hinf_norm(acl, bcl, ccl, dcl),
                    "cl_max_re": float(np.max(np.linalg.eigvals(acl).real)), "k_order": int(ak.shape[0])}
        if r == "hsvd":
            # control.hsvd takes sqrt(eig(Wc Wo)), which can come back complex with rounding-level
            # imaginary parts; the real parts are its values.
            hsv = np.sort(np.real(np.asarray(result[-1] if isinstance(result, tuple) else result)))[::-1]
            return {"hsv": [float(x) for x in hsv[:5]]}
        if r in ("balred", "hankelmr"):
            nr, ar, br, cr, dr, hsv = result
            return {"nr": int(nr), "err_hinf": error_norm(p, ar, br, cr, dr),
                    "hsv": [float(x) for x in np.asarray(hsv)[:5]]}
        if r == "h1":
            h = result
            return {"h_bins": [[[float(h[k, i, j].real), float(h[k, i, j].imag)]
                                for i in range(h.shape[1]) for j in range(h.shape[2])]
                               for k in p["check_bins"] if k < h.shape[0]]}
    except Exception as e:  # the check is a diagnostic, never fatal
        return {"check_failed": f"{type(e).__name__}: {e}"}
    return None


def h1_csd(u, y, fs, nperseg, noverlap):
    """MIMO H1 = S_yu S_uu^-1 per bin from scipy.signal.csd (Hann, constant detrend):
    S_uu[i, j] = csd(u_j, u_i) = E[U_i conj(U_j)], S_yu[i, j] = csd(u_j, y_i)."""
    kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=noverlap, detrend="constant")
    nu, ny = len(u), len(y)
    suu = np.stack([np.stack([scipy.signal.csd(u[j], u[i], **kw)[1] for j in range(nu)], -1)
                    for i in range(nu)], -2)
    syu = np.stack([np.stack([scipy.signal.csd(u[j], y[i], **kw)[1] for j in range(nu)], -1)
                    for i in range(ny)], -2)
    # H S_uu = S_yu  <=>  S_uu^T H^T = S_yu^T, one batched solve over the bins.
    return np.swapaxes(np.linalg.solve(np.swapaxes(suu, -1, -2), np.swapaxes(syu, -1, -2)), -1, -2)


def peers_for(p, problem_dir):
    """(peer name, zero-argument callable) pairs for one problem, or (name, reason string)
    for a peer that is not available; inputs built here, outside the timed region."""
    r, n = p["routine"], p["n"]
    out = []
    if r in ("lyap", "dlyap"):
        a, q = F(p["A"]), F(p["Q"])
        dico = "C" if r == "lyap" else "D"
        u = F(np.zeros((n, n)))
        # SB03MD with trana='T' solves A X + X A' = scale*C (cont.) / A X A' - X = scale*C
        # (disc.); C = -Q. SB03MD overwrites C, so each call gets a fresh copy (O(n^2)).
        out.append((f"slycot.sb03md(dico='{dico}')",
                    lambda: slycot.sb03md(n, -q.copy(order="F"), a.copy(order="F"), u.copy(order="F"),
                                          dico, job="X", trana="T")))
        if r == "lyap":
            out.append(("scipy.linalg.solve_continuous_lyapunov",
                        lambda: scipy.linalg.solve_continuous_lyapunov(a, -q)))
        else:
            out.append(("scipy.linalg.solve_discrete_lyapunov",
                        lambda: scipy.linalg.solve_discrete_lyapunov(a, q)))
    elif r in ("care", "dare"):
        a, b, q, rr = F(p["A"]), F(p["B"]), F(p["Q"]), F(p["R"])
        m = b.shape[1]
        dico = "C" if r == "care" else "D"
        out.append((f"slycot.sb02od(dico='{dico}')",
                    lambda: slycot.sb02od(n, m, a, b, q, rr, dico)))
        f = scipy.linalg.solve_continuous_are if r == "care" else scipy.linalg.solve_discrete_are
        out.append((f"scipy.linalg.{f.__name__}", lambda: f(a, b, q, rr)))
    elif r == "freqresp":
        a, b, c, d = F(p["A"]), F(p["B"]), F(p["C"]), F(p["D"])
        m, pp = b.shape[1], c.shape[0]
        jw = [1j * w for w in p["w"]]

        def tb05ad_loop():
            # Hessenberg form once (job='AG'), then one Hessenberg solve per frequency ('NH').
            res = slycot.tb05ad(n, m, pp, jw[0], a.copy(order="F"), b.copy(order="F"),
                                c.copy(order="F"), job="AG")
            at, bt, ct = res[0], res[1], res[2]
            g = [res[4] + d]
            for s in jw[1:]:
                g.append(slycot.tb05ad(n, m, pp, s, at, bt, ct, job="NH")[0] + d)
            return g

        out.append(("slycot.tb05ad (Hessenberg once, then NH)", tb05ad_loop))
        sys_ = control.ss(a, b, c, d)
        w = np.array(p["w"])
        out.append(("control.StateSpace.frequency_response", lambda: sys_.frequency_response(w)))
    elif r == "hinfnorm":
        a, b, c, d = F(p["A"]), F(p["B"]), F(p["C"]), F(p["D"])
        m, pp = b.shape[1], c.shape[0]
        e = F(np.eye(n))
        out.append(("slycot.ab13dd(tol=1e-10)",
                    lambda: slycot.ab13dd("C", "I", "N", "D", n, m, pp, a, e, b, c, d, 1e-10)))
    elif r == "h2norm":
        a, b, c, d = F(p["A"]), F(p["B"]), F(p["C"]), F(p["D"])
        m, pp = b.shape[1], c.shape[0]
        out.append(("slycot.ab13bd(jobn='H')",
                    lambda: slycot.ab13bd("C", "H", n, m, pp, a.copy(order="F"), b.copy(order="F"),
                                          c.copy(order="F"), d.copy(order="F"))))
    elif r == "zeros":
        a, b, c, d = F(p["A"]), F(p["B"]), F(p["C"]), F(p["D"])
        m, pp = b.shape[1], c.shape[0]

        def ab08nd():
            res = slycot.ab08nd(n, m, pp, a, b, c, d, equil="N")
            nu, af, bf = res[0], res[8], res[9]
            return scipy.linalg.eigvals(af[:nu, :nu], bf[:nu, :nu])

        out.append(("slycot.ab08nd(equil='N') + scipy eigvals", ab08nd))
    elif r in ("hsvd", "balred", "hankelmr"):
        a, b, c, d = F(p["A"]), F(p["B"]), F(p["C"]), F(p["D"])
        m, pp = b.shape[1], c.shape[0]
        nr = p["nr"]
        lib = slicot_ctypes.load()
        lib_why = "Debian libslicot0 (SLICOT 5.0) not installed; run `cargo xtask peers --with-libslicot`"
        lib_name = "libslicot 5.0 {} (ctypes; " + (slicot_ctypes.blas_name() if lib else "not installed") + ")"
        if r == "hsvd":
            # slycot 0.7.1 does not wrap AB13AD; AB09AD with nr = n computes the same square-root
            # HSVs (and a minimal realization), control.hsvd forms two Gramians by SB03MD.
            out.append(("slycot.ab09ad(job='B', equil='N', nr=n) (HSV)",
                        lambda: slycot.ab09ad("C", "B", "N", n, m, pp, a.copy(order="F"),
                                              b.copy(order="F"), c.copy(order="F"), nr=n)))
            sys_ = control.ss(a, b, c, d)
            out.append(("control.hsvd", lambda: control.hsvd(sys_)))
            if lib is not None:
                out.append((lib_name.format("AB13AD"), lambda: slicot_ctypes.ab13ad(lib, a, b, c)))
            else:
                out.append((lib_name.format("AB13AD"), lib_why))
        elif r == "balred":
            def ab09ad():
                nr_, ar, br, cr, hsv = slycot.ab09ad("C", "B", "N", n, m, pp, a.copy(order="F"),
                                                     b.copy(order="F"), c.copy(order="F"), nr=nr)
                return nr_, ar[:nr_, :nr_], br[:nr_, :], cr[:, :nr_], d, hsv

            out.append(("slycot.ab09ad(job='B', equil='N')", ab09ad))
        else:
            # slycot 0.7.1 does not wrap AB09CD (optimal Hankel-norm approximation).
            if lib is not None:
                out.append((lib_name.format("AB09CD"), lambda: slicot_ctypes.ab09cd(lib, a, b, c, d, nr)))
            else:
                out.append((lib_name.format("AB09CD"), lib_why))
    elif r == "hinfsyn":
        a, b, c, d = F(p["A"]), F(p["B"]), F(p["C"]), F(p["D"])
        m, pp = b.shape[1], c.shape[0]
        ncon, nmeas = p["ncon"], p["nmeas"]
        nw, nz = m - ncon, pp - nmeas
        gtol = p.get("gtol", 1e-4)
        # Start gamma = 2*||P11||inf, admissible with K = 0 for the stable plant (as in
        # TIMINGS.md); SB10AD then bisects down to the optimum within GTOL.
        gamma0 = 2.0 * hinf_norm(a, b[:, :nw], c[:nz, :], d[:nz, :nw])
        out.append((f"slycot.sb10ad(job=1, gtol={gtol:g})",
                    lambda: slycot.sb10ad(n, m, pp, ncon, nmeas, gamma0, a, b, c, d, job=1, gtol=gtol)))
    elif r == "h1":
        raw = np.fromfile(os.path.join(problem_dir, p["data_file"]), dtype="<f8").reshape(4, n)
        u, y = [raw[0].copy(), raw[1].copy()], [raw[2].copy(), raw[3].copy()]
        fs, nper, nov = p["fs"], p["nperseg"], p["noverlap"]
        out.append(("scipy.signal.csd x8 + batched 2x2 solve",
                    lambda: h1_csd(u, y, fs, nper, nov)))
    return out


def main(files):
    threads = blas_threads()
    for path in files:
        with open(path) as fh:
            p = json.load(fh)
        for name, f in peers_for(p, os.path.dirname(os.path.abspath(path))):
            if isinstance(f, str):
                rec = {"unavailable": f}
            else:
                try:
                    med, mn, calls = time_calls(f)
                    rec = {"median_s": med, "min_s": mn, "calls": calls}
                    c = summarize(p, name, f())
                    if c is not None:
                        rec["result"] = c
                except Exception as e:  # a peer failure is data, not a crash
                    rec = {"error": f"{type(e).__name__}: {e}"}
                    print(f"time_peers: {p['routine']} n={p['n']} {name}: {rec['error']}", file=sys.stderr)
            rec.update({"routine": p["routine"], "n": p["n"], "peer": name, "blas_threads": threads})
            print(json.dumps(rec), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
