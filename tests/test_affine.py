"""Eq. 2-6: local and global affine transforms."""

import numpy as np
import pytest

from snhc_gl.face import affine


def test_eq4_recovers_a_known_affine_exactly():
    rng = np.random.default_rng(1)
    src = rng.uniform(0, 500, (144, 3, 2))
    T_true = np.empty((144, 3, 2))
    T_true[:, :2] = rng.uniform(-2, 2, (144, 2, 2))
    T_true[:, 2] = rng.uniform(-50, 50, (144, 2))
    dst = np.einsum("nki,nij->nkj", affine.homogeneous(src), T_true)
    T, ok = affine.local_transforms(src, dst)
    assert ok.all()
    assert np.allclose(T, T_true, atol=1e-8)


def test_degenerate_triangles_are_handled_not_nan():
    src = np.array([[[0, 0], [1, 1], [2, 2]], [[0, 0], [4, 0], [0, 3]]], float)
    dst = src + [5, -2]
    T, ok = affine.local_transforms(src, dst)
    assert ok.tolist() == [False, True]
    assert np.isfinite(T).all()
    assert np.allclose(affine.apply(T[0], src[0]), dst[0])  # a pure translation here


def test_eq6_recovers_a_global_transform_from_noisy_points():
    rng = np.random.default_rng(2)
    T_true = np.array([[1.1, 0.2], [-0.15, 0.9], [12.0, -7.0]])
    src = rng.uniform(0, 400, (85, 2))
    dst = affine.apply(T_true, src)
    assert np.allclose(affine.global_transform(src, dst), T_true, atol=1e-9)
    noisy = dst + rng.normal(0, 0.5, dst.shape)
    T = affine.global_transform(src, noisy)
    assert np.abs(T[:2] - T_true[:2]).max() < 0.01 and np.abs(T[2] - T_true[2]).max() < 0.5
    # least squares: no other transform fits the noisy points better
    resid = np.sum((affine.apply(T, src) - noisy) ** 2)
    assert resid <= np.sum((affine.apply(T_true, src) - noisy) ** 2)


def test_eq6_needs_three_non_collinear_points():
    with pytest.raises(ValueError):
        affine.global_transform([[0, 0], [1, 1]], [[0, 0], [1, 1]])
    with pytest.raises(ValueError):
        affine.global_transform([[0, 0], [1, 1], [2, 2]], [[0, 0], [1, 1], [2, 2]])
