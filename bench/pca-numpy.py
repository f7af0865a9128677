#!/usr/bin/python3
"""The yardstick of `lasmap-pca build` (issue 14): what a user would write
instead with numpy and OpenBLAS. Read a binary scan set (docs/formats.md),
clamp the ranges to the PCA's maximum range (no echo counts as it), centre,
take the covariance X^T X / (M - 1), its eigenpairs (eigh), keep those
holding the share of the variance asked, project every scan, and save the
mean, the eigenvalues, the kept eigenvectors, the projection and the poses.

    /usr/bin/python3 bench/pca-numpy.py SET.lss OUT.npz [MAX_RANGE_M [SHARE]]

(12 m and 0.99 by default, as lasmap-pca build.) Debian's python3-numpy
uses the system BLAS (OpenBLAS through the alternatives), both cores.
"""
import sys

import numpy as np


def main(argv):
    if len(argv) not in (3, 4, 5):
        sys.exit(__doc__)
    path, out = argv[1], argv[2]
    cap = float(argv[3]) if len(argv) > 3 else 12.0
    share = float(argv[4]) if len(argv) > 4 else 0.99
    head = np.fromfile(path, dtype=np.uint8, count=64)
    if head[:8].tobytes() != b"LMSCNSET":
        sys.exit(path + ": not a binary scan set")
    n = int(head[16:20].view("<u4")[0])
    m = int(head[24:32].view("<u8")[0])
    max_range = float(head[48:56].view("<f8")[0])
    rec = np.dtype([("pose", "<f8", 3), ("r", "<f4", n)])
    data = np.fromfile(path, dtype=rec, count=m, offset=64)
    cap = min(cap, max_range) if cap > 0 else max_range
    x = np.minimum(data["r"], np.float32(cap))  # +inf (no echo) becomes cap
    mean = x.mean(axis=0, dtype=np.float64).astype(np.float32)
    x -= mean
    cov = (x.T @ x) / np.float32(m - 1)
    vals, vecs = np.linalg.eigh(cov)
    vals, vecs = vals[::-1], vecs[:, ::-1]
    held = np.cumsum(vals) / vals.sum()
    k = int(np.searchsorted(held, share) + 1)
    feature = np.ascontiguousarray(vecs[:, :k].T)
    final = x @ feature.T
    np.savez(out, mean=mean, eigenvalues=vals, feature_vector=feature,
             final_data=final, poses=data["pose"])
    print("%d scans of %d rays, %d eigenvectors at %.2f %%" % (m, n, k, 100 * held[k - 1]))


if __name__ == "__main__":
    main(sys.argv)
