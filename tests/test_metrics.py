"""Error metrics and the heatmap, on images whose errors are known by construction."""

import numpy as np
import pytest

from app.core.metrics import error_heatmap, error_metrics


def test_metrics_of_a_known_error():
    reference = np.full((10, 10, 3), 0.5)
    image = reference.copy()
    image[0, 0, 1] += 4 / 255  # one channel of one pixel off by 4 LSB
    mask = np.ones((10, 10), bool)
    metrics = error_metrics(image, reference, mask)
    assert metrics.max_lsb == pytest.approx(4)
    assert metrics.rmse_lsb == pytest.approx(np.sqrt(16 / 300))
    assert metrics.psnr_db == pytest.approx(20 * np.log10(255 / np.sqrt(16 / 300)))
    assert metrics.pixels == 100


def test_uncovered_pixels_do_not_count():
    reference = np.zeros((4, 4, 3))
    image = np.ones((4, 4, 3))
    mask = np.zeros((4, 4), bool)
    mask[1, 1] = True
    image[1, 1] = 0
    metrics = error_metrics(image, reference, mask)
    assert metrics.max_lsb == 0 and metrics.as_json()["psnr_db"] is None
    with pytest.raises(ValueError):
        error_metrics(image, reference, np.zeros((4, 4), bool))


def test_heatmap_brightens_with_error_and_greys_the_background():
    reference = np.zeros((1, 9, 3))
    image = (np.arange(9) / 255.0)[None, :, None].repeat(3, axis=-1)
    mask = np.ones((1, 9), bool)
    mask[0, 8] = False
    heat = error_heatmap(image, reference, mask, full_scale_lsb=7).astype(int).sum(axis=-1)[0]
    assert (np.diff(heat[:8]) > 0).all()  # monotonic in the error
    assert heat[0] < 10 and heat[7] == 3 * 255
    assert (error_heatmap(image, reference, mask, 7)[0, 8] == 96).all()
