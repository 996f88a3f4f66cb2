"""The issue's two models users bring, shot at defaults: a gear-like CAD part (41k faces, teeth, a hub
hole and ribs, flat facets meeting at hard edges, an STL without normals) and a 16k-face noisy scan
without normals. Neither may speckle: OIM's p99 <= 3 LSB and its max <= 2 x p99 + 16."""

import json

import pytest

import faulty_models
from cad_models import gear_stl
from test_cli import oim


def _oim_error(model, folder):
    run = oim("shot", str(model), "--out-dir", str(folder), "--size", "800x800")
    assert run.returncode == 0, run.stderr
    return json.loads((folder / "metrics.json").read_text())


@pytest.mark.slow  # two unwraps of thousands of faces (about 12 s and 9 s on the shared 2-core machine)
@pytest.mark.parametrize("make", ["gear", "scan"])
def test_a_cad_part_and_a_noisy_scan_do_not_speckle_at_defaults(tmp_path, make):
    model = gear_stl(tmp_path / "gear.stl") if make == "gear" else faulty_models.noisy_scan(tmp_path, rows=64)
    metrics = _oim_error(model, tmp_path / "out")
    error = metrics["modes"]["oim"]
    assert error["p99_lsb"] <= 3.0, error
    assert error["max_lsb"] <= 2 * error["p99_lsb"] + 16, error
    if make == "scan":  # its noise is not taken for edges, whatever its face count
        assert metrics["model"]["faces"] < 20_000 and "against scan noise" in metrics["model"]["normals"], metrics["model"]
