import numpy as np
import pytest

import snnctrl


def test_presets_as_systems():
    di = snnctrl.double_integrator()
    assert di.is_controllable() and di.is_observable()
    K, _, _ = di.lqr(np.eye(2), [[1.0]])
    np.testing.assert_allclose(K, [[1, np.sqrt(3)]])
    cw = snnctrl.clohessy_wiltshire()
    n = snnctrl.mean_motion()
    assert n == pytest.approx(1.1332e-3, rel=1e-4)
    assert cw.A[5, 2] == pytest.approx(3 * n * n) and cw.A[5, 5] == 0
    pc = snnctrl.clohessy_wiltshire(variant="paper-code")
    assert pc.A[5, 5] == pytest.approx(2 * n * n) and pc.A[5, 2] == 0
    printed = snnctrl.LinearSystem([[0, 0], [0, 1]], [0, 1], [1, 0])  # Eq. (27) as printed
    assert not printed.is_controllable() and not printed.is_stabilizable()


def test_zoh_and_noise_covariance():
    Ad, Bd = snnctrl.double_integrator().zoh(0.5)
    np.testing.assert_allclose(Ad, [[1, 0.5], [0, 1]])
    np.testing.assert_allclose(Bd, [[0.125], [0.5]])
    Qd = snnctrl.double_integrator().process_noise_covariance(np.eye(2), 0.5)
    np.testing.assert_allclose(Qd, [[0.5 + 0.125 / 3, 0.125], [0.125, 0.5]])
    with pytest.raises(ValueError, match="dt"):
        snnctrl.double_integrator().zoh(0.0)


def test_bad_systems():
    with pytest.raises(ValueError, match="A"):
        snnctrl.LinearSystem([[0, 1]], [0, 1], [1, 0])
    with pytest.raises(ValueError, match="C"):
        snnctrl.LinearSystem(np.eye(2), [0, 1], [1, 0, 0])
    with pytest.raises(ValueError, match="variant"):
        snnctrl.clohessy_wiltshire(variant="other")
