"""Plain-numpy reference implementations of the information math (independent of the engine).

Written from the paper's definitions, eq. (4)-(7), and the documented discretisation
convention, so the tests compare the Rust engine against a second, naive implementation.
"""

from __future__ import annotations

import math

import numpy as np


def normal_cdf(t: float) -> float:
    return 0.5 * math.erfc(-t / math.sqrt(2.0))


def gaussian_likelihood(sigma: float, num_classes: int) -> np.ndarray:
    """Unit-bin discretised normal over readings 1..K, rows renormalised."""
    classes = np.arange(1, num_classes + 1)
    matrix = np.empty((num_classes, num_classes))
    for i, x in enumerate(classes):
        for j, z in enumerate(classes):
            matrix[i, j] = normal_cdf((z + 0.5 - x) / sigma) - normal_cdf((z - 0.5 - x) / sigma)
    return matrix / matrix.sum(axis=1, keepdims=True)


def entropy(p: np.ndarray) -> float:
    """eq. (5) in bits with 0 log 0 = 0."""
    p = np.asarray(p, dtype=float)
    nz = p[p > 0]
    return float(-(nz * np.log2(nz)).sum())


def posterior(prior: np.ndarray, likelihood: np.ndarray, column: int) -> np.ndarray:
    """eq. (4): p(x | z) proportional to p(z | x) p(x)."""
    unnormalised = prior * likelihood[:, column]
    return unnormalised / unnormalised.sum()


def conditional_entropy(prior: np.ndarray, likelihood: np.ndarray) -> float:
    """eq. (6): H(X|Z) = sum_z p(z) H(X | z)."""
    pz = prior @ likelihood
    return float(sum(pz[j] * entropy(posterior(prior, likelihood, j)) for j in range(len(pz)) if pz[j] > 0))


def mutual_information(prior: np.ndarray, likelihood: np.ndarray) -> float:
    """eq. (7): V = H(X) - H(X | Z)."""
    return entropy(prior) - conditional_entropy(prior, likelihood)


def expected_entropy_per_class(prior: np.ndarray, likelihood: np.ndarray) -> np.ndarray:
    """For each true x: sum_z p(z | x) H(X | z)."""
    pz = prior @ likelihood
    h = np.array([entropy(posterior(prior, likelihood, j)) if pz[j] > 0 else 0.0 for j in range(likelihood.shape[1])])
    return likelihood @ h
