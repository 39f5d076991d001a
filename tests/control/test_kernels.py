"""The compiled sample loops give the numbers of their plain-Python source."""

from __future__ import annotations

import numpy as np
import pytest

from biped.control import kernels
from biped.control.kernels import lti_states, preview_loop
from biped.control.preview import PreviewController, design_preview_servo
from biped.errors import ValidationError
from biped.gait.lipm import ZmpModel


def test_kernels_are_compiled_where_numba_is_installed() -> None:
    # numba is a dependency: without it the planners run ~100x slower, which CI must see.
    assert kernels.COMPILED
    assert hasattr(preview_loop, "py_func")


def test_lti_kernel_equals_its_python_source() -> None:
    rng = np.random.default_rng(7)
    a = 0.3 * rng.standard_normal((5, 5))
    b = rng.standard_normal((5, 2))
    forcing = rng.standard_normal((300, 3, 2))
    x0 = rng.standard_normal((3, 5))
    compiled = lti_states(a, b, forcing, x0)
    plain = np.empty_like(compiled)
    kernels._lti_loop.py_func(a, b, forcing, x0, plain)
    np.testing.assert_allclose(compiled, plain, rtol=1e-13, atol=1e-13)


def test_preview_kernel_equals_its_python_source() -> None:
    servo = design_preview_servo(*ZmpModel(0.5).discrete(1e-3), 0.1, 1.0, 50)
    rng = np.random.default_rng(3)
    reference = np.cumsum(rng.standard_normal((400, 2)) * 1e-3, axis=0)
    preview = rng.standard_normal((400, 2)) * 1e-3
    x0 = rng.standard_normal((2, 3)) * 1e-2
    results = []
    for run in (preview_loop, preview_loop.py_func):
        x, u, y = np.empty((400, 2, 3)), np.empty((400, 2)), np.empty((400, 2))
        run(
            servo.a_d,
            servo.b_d,
            servo.c_d,
            servo.k_e,
            servo.k_x,
            reference,
            preview,
            x0,
            0.2,
            x,
            u,
            y,
        )
        results.append((x, u, y))
    for compiled, plain in zip(*results, strict=True):
        np.testing.assert_allclose(compiled, plain, rtol=1e-12, atol=1e-13)
    # y is C_d x at every sample.
    x, _, y = results[0]
    np.testing.assert_allclose(y, x @ servo.c_d, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("a", "b", "forcing", "x0", "field"),
    [
        (np.eye(2)[:1], np.ones((2, 1)), np.zeros((3, 1, 1)), np.zeros((1, 2)), "a"),
        (np.eye(2), np.ones((3, 1)), np.zeros((3, 1, 1)), np.zeros((1, 2)), "b"),
        (np.eye(2), np.ones((2, 1)), np.zeros((3, 1, 2)), np.zeros((1, 2)), "forcing"),
        (np.eye(2), np.ones((2, 1)), np.zeros((3, 1, 1)), np.zeros((2, 2)), "x0"),
        (np.eye(2) * np.nan, np.ones((2, 1)), np.zeros((3, 1, 1)), np.zeros((1, 2)), "a"),
    ],
)
def test_lti_states_names_the_bad_argument(
    a: np.ndarray, b: np.ndarray, forcing: np.ndarray, x0: np.ndarray, field: str
) -> None:
    with pytest.raises(ValidationError) as caught:
        lti_states(a, b, forcing, x0)
    assert caught.value.field == field


def test_lti_kernel_is_the_recursion_it_names() -> None:
    # X(j+1) = a X(j) + b v(j), written out with numpy matrix products, for two runs.
    rng = np.random.default_rng(11)
    a = 0.4 * rng.standard_normal((4, 4))
    b = rng.standard_normal((4, 2))
    forcing = rng.standard_normal((60, 2, 2))
    x0 = rng.standard_normal((2, 4))
    result = lti_states(a, b, forcing, x0)
    x = x0.copy()
    for j in range(60):
        np.testing.assert_allclose(result[j], x, rtol=1e-12, atol=1e-12)
        x = x @ a.T + forcing[j] @ b.T


def test_preview_kernel_is_the_controller_stepped_on_its_plant() -> None:
    # The online controller of biped.control.preview, stepped on the plant with its window of
    # N + 1 references, against the kernel fed the preview term p(j) = Σ K2(i) Δr(j+i)
    # summed here directly (the reference holds its last value past its end).
    servo = design_preview_servo(*ZmpModel(0.5).discrete(1e-3), 0.1, 1.0, 5)
    rng = np.random.default_rng(5)
    reference = np.cumsum(rng.standard_normal(200) * 1e-3)
    padded = np.concatenate((reference, np.full(5, reference[-1])))
    preview = np.array([servo.k_preview @ np.diff(padded[j : j + 6]) for j in range(200)])
    x0 = np.array([[0.01, -0.02, 0.3]])
    x, u, y = np.empty((200, 1, 3)), np.empty((200, 1)), np.empty((200, 1))
    preview_loop(
        servo.a_d,
        servo.b_d,
        servo.c_d,
        servo.k_e,
        servo.k_x,
        reference[:, None],
        preview[:, None],
        x0,
        0.2,
        x,
        u,
        y,
    )
    controller = PreviewController(servo, u_prev=0.2)
    state = x0[0].copy()
    for j in range(200):
        np.testing.assert_allclose(x[j, 0], state, rtol=0, atol=1e-12)
        expected = controller.step(state, padded[j : j + 6])
        assert u[j, 0] == pytest.approx(expected, abs=1e-12)
        assert y[j, 0] == pytest.approx(servo.c_d @ state, abs=1e-15)
        state = servo.a_d @ state + servo.b_d * expected
