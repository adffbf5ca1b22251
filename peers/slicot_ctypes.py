"""Direct calls into Debian's libslicot0 (SLICOT 5.0, gfortran) through ctypes, for the two
routines slycot 0.7.1 does not wrap: AB09CD (optimal Hankel-norm approximation) and AB13AD
(Hankel singular values of the stable part).

Fortran calling convention of gfortran: every argument by reference, column-major arrays,
and one hidden `size_t` length per CHARACTER argument appended after the visible ones.
Workspace sizes are the documented minima of SLICOT 5.0 (AB09CD: LDWORK >= max(LDW1, LDW2),
LDW1 = N(2N + max(N,M,P) + 5) + N(N+1)/2, LDW2 = N(M+P+2) + 2MP + min(N,M) +
max(3M+1, min(N,M)+P); AB13AD: LDWORK >= N(max(N,M,P) + 5) + N(N+1)/2), doubled for speed.

The library links the system BLAS/LAPACK (Debian's reference BLAS unless an optimized
alternative is installed), not the OpenBLAS inside the slycot wheel: say so next to every
timing taken through this module.
"""

import ctypes
import ctypes.util
import os

import numpy as np

_c_int = ctypes.c_int
_c_double = ctypes.c_double


def load():
    """The library, or None when libslicot is not installed."""
    name = ctypes.util.find_library("slicot")
    for cand in ([name] if name else []) + ["libslicot.so.0", "libslicot.so"]:
        try:
            return ctypes.CDLL(cand)
        except OSError:
            continue
    return None


def blas_name():
    """Which BLAS the loaded libslicot resolved to (from /proc/self/maps), for the peer's
    name: the timing of a SLICOT routine depends on it as much as on SLICOT."""
    try:
        with open("/proc/self/maps") as fh:
            paths = {line.split()[-1] for line in fh if "libblas" in line or "openblas" in line}
    except OSError:
        return "BLAS unknown"
    system = sorted(os.path.realpath(x) for x in paths if "site-packages" not in x and x.startswith("/"))
    if not system:
        return "BLAS unknown"
    if any("openblas" in x for x in system):
        return "system OpenBLAS"
    if any("/blas/" in x for x in system):
        return "Debian reference BLAS"
    return os.path.basename(system[0])


def _i(x):
    return ctypes.byref(_c_int(int(x)))


def _d(x):
    return ctypes.byref(_c_double(float(x)))


def _ch(s):
    return ctypes.c_char_p(s.encode())


def _arr(a):
    return a.ctypes.data_as(ctypes.POINTER(_c_double))


def _len1():
    return ctypes.c_size_t(1)


def ab13ad(lib, a, b, c, alpha=0.0):
    """Hankel singular values of the alpha-stable part: returns (hankel_norm, ns, hsv[:ns])."""
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    a = np.array(a, dtype=float, order="F")
    b = np.array(b, dtype=float, order="F")
    c = np.array(c, dtype=float, order="F")
    hsv = np.zeros(max(1, n))
    ldwork = 2 * max(1, n * (max(n, m, p) + 5) + n * (n + 1) // 2)
    dwork = np.zeros(ldwork)
    ns, info = _c_int(0), _c_int(0)
    f = lib.ab13ad_
    f.restype = _c_double
    norm = f(_ch("C"), _ch("N"), _i(n), _i(m), _i(p), _d(alpha), _arr(a), _i(max(1, n)),
             _arr(b), _i(max(1, n)), _arr(c), _i(max(1, p)), ctypes.byref(ns), _arr(hsv),
             _arr(dwork), _i(ldwork), ctypes.byref(info), _len1(), _len1())
    if info.value != 0:
        raise RuntimeError(f"AB13AD INFO = {info.value}")
    return norm, ns.value, hsv[: ns.value]


def ab09cd(lib, a, b, c, d, nr):
    """Optimal Hankel-norm approximation of order nr (ORDSEL = 'F', EQUIL = 'N'):
    returns (nr, Ar, Br, Cr, Dr, hsv) like the slycot reductions."""
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    a = np.array(a, dtype=float, order="F")
    b = np.array(b, dtype=float, order="F")
    c = np.array(c, dtype=float, order="F")
    d = np.array(d, dtype=float, order="F")
    hsv = np.zeros(max(1, n))
    ldw1 = n * (2 * n + max(n, m, p) + 5) + n * (n + 1) // 2
    ldw2 = n * (m + p + 2) + 2 * m * p + min(n, m) + max(3 * m + 1, min(n, m) + p)
    ldwork = 2 * max(1, ldw1, ldw2)
    dwork = np.zeros(ldwork)
    iwork = np.zeros(max(1, 2 * n, 2 * m) + 8, dtype=np.int32)
    nr_, iwarn, info = _c_int(int(nr)), _c_int(0), _c_int(0)
    lib.ab09cd_(_ch("C"), _ch("N"), _ch("F"), _i(n), _i(m), _i(p), ctypes.byref(nr_),
                _arr(a), _i(max(1, n)), _arr(b), _i(max(1, n)), _arr(c), _i(max(1, p)),
                _arr(d), _i(max(1, p)), _arr(hsv), _d(0.0), _d(0.0),
                iwork.ctypes.data_as(ctypes.POINTER(_c_int)), _arr(dwork), _i(ldwork),
                ctypes.byref(iwarn), ctypes.byref(info), _len1(), _len1(), _len1())
    if info.value != 0:
        raise RuntimeError(f"AB09CD INFO = {info.value}")
    k = nr_.value
    return k, a[:k, :k].copy(), b[:k, :].copy(), c[:, :k].copy(), d.copy(), hsv
