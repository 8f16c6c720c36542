"""The error measure: the mean over the pixels the display shows, the all-pixel mean beside it,
on hand-made images whose errors are known exactly."""
import numpy as np
import pytest

from framework.metrics import DISPLAYED_LEVEL, compare, displayed


def _half_black(sky_error: float) -> tuple[np.ndarray, np.ndarray]:
    """A 4x4 reference whose left half is black space and right half sky of radiance 0.5; the
    image is exact in space and `sky_error` too bright in the sky."""
    truth = np.zeros((4, 4, 3))
    truth[:, 2:] = 0.5
    return truth * (1.0 + sky_error), truth


def test_black_space_does_not_dilute_the_error():
    image, truth = _half_black(0.02)
    error = compare(image, truth, exposure=2.0)
    assert error.mean_relative == pytest.approx(0.02)
    assert error.mean_all_pixels == pytest.approx(0.01)
    assert error.displayed_fraction == pytest.approx(0.5)
    assert error.p99_relative == pytest.approx(0.02)
    # 1 - exp(-2 * 0.51) and 1 - exp(-2 * 0.5) in 8-bit levels: 163.05 and 161.2 round to 163 and 161.
    assert error.max_display_levels == 2


def test_a_pixel_the_image_lights_where_the_reference_is_black_is_displayed():
    truth = np.zeros((2, 2, 3))
    image = truth.copy()
    image[0, 0] = 0.1
    mask = displayed(image, truth, exposure=2.0)
    assert mask.tolist() == [[True, False], [False, False]]
    # 0.1 against a floor of 1e-3: an error of 100 on the one displayed pixel.
    assert compare(image, truth, 2.0).mean_relative == pytest.approx(100.0)


def test_the_threshold_is_half_an_8_bit_level_after_the_exposure():
    # 1 - exp(-exposure I) = 0.5 / 255 at I = -ln(1 - 0.5 / 255) / exposure.
    exposure = 4.0
    at = -np.log(1.0 - DISPLAYED_LEVEL) / exposure
    truth = np.array([[[at * 0.99, 0.0, 0.0], [0.0, 0.0, at * 1.01]]])
    assert displayed(truth, truth, exposure).tolist() == [[False, True]]


def test_a_non_finite_pixel_is_displayed_and_counted():
    truth = np.zeros((1, 2, 3))
    image = truth.copy()
    image[0, 1, 2] = np.nan
    error = compare(image, truth, 2.0)
    assert error.non_finite == 1 and error.mean_relative > 1e29


def test_a_black_view_is_measured_over_every_pixel():
    truth = np.zeros((2, 2, 3))
    image = np.full((2, 2, 3), 1e-4)       # under half a level: nothing displayed
    error = compare(image, truth, 2.0)
    assert error.displayed_fraction == 0.0
    assert error.mean_relative == pytest.approx(0.1) == error.mean_all_pixels
