#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Convert an official SMPL model pickle (e.g. basicModel_neutral_lbs_10_207_0_v1.0.0.pkl, or
SMPL_NEUTRAL.pkl) into the SMPL-format safetensors file vmp reads (see docs/FORMATS.md "Body models").

The official files are Python 2 pickles holding chumpy objects and a scipy.sparse J_regressor. This
script needs neither package: it unpickles those classes into stand-ins and keeps only their arrays.

  /usr/bin/python3 vmp/reference/convert_smpl.py SMPL_NEUTRAL.pkl smpl_neutral.safetensors

The SMPL licence forbids redistribution: keep the output next to the input, not in a repository.
"""
import argparse
import os
import pickle
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402

KEYS = ("v_template", "shapedirs", "posedirs", "J_regressor", "weights", "kintree_table", "f")


class _Stand_in:
    """Takes the pickled state of a chumpy or scipy object; to_array() finds the numbers in it."""

    def __init__(self, *args, **kwargs):
        self.state = {}

    def __setstate__(self, state):
        self.state = state if isinstance(state, dict) else {"_state": state}


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if module.startswith("chumpy") or module.startswith("scipy"):
            return _Stand_in
        return super().find_class(module, name)


def to_array(name, value):
    if isinstance(value, np.ndarray):
        return value
    if isinstance(value, _Stand_in):
        s = value.state
        if all(k in s for k in ("data", "indices", "indptr")):  # scipy.sparse csc/csr
            shape = s.get("_shape", s.get("shape"))
            dense = np.zeros(shape, dtype=np.float64)
            data, indices, indptr = (np.asarray(s[k]) for k in ("data", "indices", "indptr"))
            csc = shape[1] + 1 == len(indptr)
            for major in range(len(indptr) - 1):
                for p in range(indptr[major], indptr[major + 1]):
                    if csc:
                        dense[indices[p], major] = data[p]
                    else:
                        dense[major, indices[p]] = data[p]
            return dense
        for k in ("x", "_x", "r", "_r", "a"):  # chumpy keeps its value under one of these
            if k in s and isinstance(s[k], (np.ndarray, _Stand_in)):
                return to_array(name, s[k])
        raise SystemExit(f"{name}: cannot find the numbers in a {type(value).__name__} (keys {sorted(s)})")
    try:
        return np.asarray(value)
    except Exception as e:  # noqa: BLE001
        raise SystemExit(f"{name}: not an array ({e})")


def convert(src, dst):
    with open(src, "rb") as f:
        model = _Unpickler(f, encoding="latin1").load()
    missing = [k for k in KEYS if k not in model]
    if missing:
        raise SystemExit(f"{src}: not an SMPL model file, missing {missing}")
    out = {}
    for k in KEYS:
        a = to_array(k, model[k])
        out[k] = a.astype(np.int64) if k in ("kintree_table", "f") else a.astype(np.float32)
    if out["shapedirs"].shape[2] > 10:  # smplx uses the first num_betas = 10
        out["shapedirs"] = out["shapedirs"][:, :, :10].copy()
    safetensors_io.save(dst, out, {"source": os.path.basename(src)})
    return out


def self_test(tmp):
    """Builds a pickle with the official file's structure (chumpy-like objects, a scipy-like sparse
    J_regressor) through stand-in modules, converts it, and checks the arrays."""
    import types

    V = 12
    rng = np.random.default_rng(0)
    arrays = {"v_template": rng.random((V, 3)), "shapedirs": rng.random((V, 3, 300)), "posedirs": rng.random((V, 3, 207)),
              "weights": rng.dirichlet(np.ones(24), V), "kintree_table": np.vstack([[4294967295, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19,
                                                    20, 21], np.arange(24)]),
              "f": rng.integers(0, V, (20, 3))}
    dense_j = np.zeros((24, V))
    dense_j[np.arange(24), rng.integers(0, V, 24)] = 1.0
    ch = types.ModuleType("chumpy.ch")
    sp = types.ModuleType("scipy.sparse.csc")

    class Ch:  # what chumpy pickles: an object whose state holds the value under "x"
        def __init__(self, x):
            self.x = x

    class csc_matrix:
        def __init__(self, d):
            cols = [np.nonzero(d[:, c])[0] for c in range(d.shape[1])]
            self.data = np.concatenate([d[r, c] for c, r in enumerate(cols)])
            self.indices = np.concatenate(cols)
            self.indptr = np.cumsum([0] + [len(r) for r in cols])
            self._shape = d.shape

    Ch.__module__, csc_matrix.__module__ = "chumpy.ch", "scipy.sparse.csc"
    Ch.__qualname__, csc_matrix.__qualname__ = "Ch", "csc_matrix"
    ch.Ch, sp.csc_matrix = Ch, csc_matrix
    names = ("chumpy", "chumpy.ch", "scipy", "scipy.sparse", "scipy.sparse.csc")
    saved = {n: sys.modules.get(n) for n in names}
    for n in names:
        sys.modules[n] = types.ModuleType(n)
    sys.modules["chumpy.ch"], sys.modules["scipy.sparse.csc"] = ch, sp
    model = {k: Ch(v) if k in ("v_template", "shapedirs", "posedirs") else v for k, v in arrays.items()}
    model["J_regressor"] = csc_matrix(dense_j)
    src, dst = os.path.join(tmp, "fake_smpl.pkl"), os.path.join(tmp, "fake_smpl.safetensors")
    with open(src, "wb") as f:
        pickle.dump(model, f, protocol=2)
    for n, m in saved.items():  # put back whatever was there (a real scipy, say)
        if m is None:
            del sys.modules[n]
        else:
            sys.modules[n] = m
    convert(src, dst)
    back, _ = safetensors_io.load(dst)
    assert np.allclose(back["v_template"], arrays["v_template"])
    assert back["shapedirs"].shape == (V, 3, 10) and np.allclose(back["shapedirs"], arrays["shapedirs"][:, :, :10])
    assert np.allclose(back["J_regressor"], dense_j)
    assert back["kintree_table"][0, 0] == 4294967295 and back["f"].shape == (20, 3)
    # The same arrays as a compressed .npz, the other container vmp reads.
    np.savez_compressed(os.path.join(tmp, "fake_smpl.npz"), **back)
    print("convert_smpl self-test: ok")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("src", nargs="?", help="official SMPL .pkl")
    ap.add_argument("dst", nargs="?", help="output .safetensors")
    ap.add_argument("--self-test", metavar="TMPDIR", help="convert a generated stand-in pickle and check it")
    a = ap.parse_args()
    if a.self_test:
        self_test(a.self_test)
    elif a.src and a.dst:
        convert(a.src, a.dst)
        print(f"wrote {a.dst}")
    else:
        ap.error("give SRC and DST, or --self-test TMPDIR")
