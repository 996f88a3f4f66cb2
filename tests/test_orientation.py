"""Faces wound the wrong way: repaired where the file has no normals, two-sided lighting for open
surfaces, and a warning when most of the picture faces away from the light and the camera."""

from __future__ import annotations

import json
from dataclasses import replace

import faulty_models
import numpy as np
import pytest
from PIL import Image

from oim import defaults
from oim.core.lighting.light import unit_light_direction
from oim.core.mesh.model import load_model
from oim.core.mesh.orientation import repair_orientation
from oim.defaults import STRATEGY_NAMES


def _outward_fraction(positions: np.ndarray, faces: np.ndarray) -> float:
    """Of a sphere about the origin: the faces whose winding normal points away from the centre."""
    corners = positions[faces].astype(np.float64)
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    return float(((normal * corners.mean(axis=1)).sum(axis=1) > 0).mean())


def _sphere():
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=2)
    return np.asarray(sphere.vertices), np.asarray(sphere.faces, np.int64)


def test_a_sphere_wound_inward_is_turned_outward_whole():
    positions, faces = _sphere()
    repair = repair_orientation(positions, faces[:, ::-1])
    assert repair.flipped == len(faces) and repair.inverted_closed == 1 and repair.surfaces == 1
    assert _outward_fraction(positions, repair.faces) == 1.0
    assert repair.note(len(faces)).startswith(f"all {len(faces):,} faces were wound inward")


def test_a_sphere_with_a_third_of_its_faces_flipped_gets_them_all_outward():
    positions, faces = _sphere()
    flip = np.random.default_rng(1).random(len(faces)) < 0.3
    repair = repair_orientation(positions, np.where(flip[:, None], faces[:, ::-1], faces))
    assert repair.flipped == flip.sum()
    assert _outward_fraction(positions, repair.faces) == 1.0
    assert f"{flip.sum():,} of {len(faces):,} faces were wound against their neighbours" in repair.note(len(faces))


def test_consistent_faces_are_left_alone_and_say_nothing():
    positions, faces = _sphere()
    repair = repair_orientation(positions, faces)
    assert repair.flipped == 0 and repair.note(len(faces)) is None
    assert np.array_equal(repair.faces, faces)


def test_an_open_surface_keeps_the_winding_most_of_it_has(tmp_path):
    sheet = load_model(faulty_models.open_sheet(tmp_path, flipped=True), crease_deg=180)
    assert sheet.notes == ()  # all of it faces down: consistent, and an open sheet has no outside
    assert (sheet.normals[:, 1] < 0).all()
    positions, faces = sheet.positions, sheet.faces.astype(np.int64)
    flip = np.zeros(len(faces), bool)
    flip[::4] = True  # a quarter against the rest
    repair = repair_orientation(positions, np.where(flip[:, None], faces[:, ::-1], faces))
    assert repair.flipped == flip.sum()
    assert np.array_equal(repair.faces, faces)


def test_two_separate_spheres_are_each_turned_on_their_own():
    positions, faces = _sphere()
    both = np.concatenate([positions - 3, positions + 3])
    both_faces = np.concatenate([faces[:, ::-1], faces + len(positions)])  # the first inward, the second right
    repair = repair_orientation(both, both_faces)
    assert repair.surfaces == 2 and repair.flipped == len(faces) and repair.inverted_closed == 1
    assert np.array_equal(repair.faces[len(faces):], both_faces[len(faces):])


def test_loading_an_inward_sphere_without_normals_gives_outward_normals_and_a_note(tmp_path):
    model = load_model(faulty_models.inward_sphere(tmp_path))
    assert (np.einsum("vk,vk->v", model.normals, model.positions) > 0).all()
    assert len(model.notes) == 1 and "wound inward" in model.notes[0] and "no normals" in model.notes[0]


def test_an_stl_soup_with_flipped_faces_loads_with_every_normal_outward(tmp_path):
    model = load_model(faulty_models.flipped_soup(tmp_path))
    assert (np.einsum("vk,vk->v", model.normals, model.positions) > 0).all()
    assert "wound against their neighbours" in model.notes[0]


def test_the_files_normals_are_trusted_and_its_winding_kept(tmp_path):
    import trimesh

    positions, faces = _sphere()
    mesh = trimesh.Trimesh(positions, faces[:, ::-1], vertex_normals=positions, process=False)
    path = tmp_path / "inward-with-normals.ply"
    path.write_bytes(trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=True))
    model = load_model(path)
    assert model.notes == ()
    assert _outward_fraction(model.positions, model.faces) == 0.0  # the winding as the file has it


def _shot(path, tmp_path, name, **changes):
    from oim.commands.shot import ShotOptions, run_shot
    from oim.core.lighting.light import Lighting

    lighting = Lighting(tuple(unit_light_direction(defaults.LIGHT_WORLD)), defaults.LIGHT_COLOUR, defaults.MATERIAL_COLOUR)
    if changes.pop("two_sided", False):
        lighting = replace(lighting, two_sided=True)
    options = ShotOptions(model=str(path), lighting=lighting, size=(160, 160), map_size=256, out_dir=tmp_path / name,
                          timing_frames=0, **changes)
    metrics = run_shot(options)
    pictures = {mode: np.asarray(Image.open(tmp_path / name / f"{mode}.png").convert("RGB")) for mode in ("vertex", "oim", "reference")}
    mask = np.asarray(Image.open(tmp_path / name / "mask.png").convert("L")) > 127
    black = {mode: float((picture.max(axis=2)[mask] <= 1).mean()) for mode, picture in pictures.items()}
    return metrics, black


@pytest.mark.parametrize("make", [faulty_models.inward_sphere, faulty_models.flipped_soup], ids=["inward", "30% flipped"])
def test_wrongly_wound_spheres_render_lit_in_every_mode(tmp_path, gl_ctx, monkeypatch, make):
    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path / "cache"))
    metrics, black = _shot(make(tmp_path), tmp_path, "shot")
    assert max(black.values()) <= 0.05, black  # before the repair: 100 % and 28 % of the reference black
    assert any("turned to one outward winding" in note for note in metrics["notes"])
    assert metrics["image"]["facing_away"] < 0.05


def test_an_open_surface_seen_from_its_back_is_warned_about_and_two_sided_lights_it(tmp_path, gl_ctx, monkeypatch):
    from oim.core.camera import OrbitCamera

    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path / "cache"))
    path = faulty_models.open_sheet(tmp_path, flipped=True)  # faces down, seen and lit from above
    camera = OrbitCamera(pitch_deg=45.0)
    metrics, black = _shot(path, tmp_path, "one-sided", camera=camera)
    assert min(black.values()) > 0.95, black
    assert metrics["image"]["facing_away"] > 0.95
    assert any("faces away from both the light and the camera" in note and "--two-sided" in note for note in metrics["notes"])

    two_sided, black = _shot(path, tmp_path, "two-sided", camera=camera, two_sided=True)
    assert max(black.values()) <= 0.05, black
    assert not any("faces away" in note for note in two_sided["notes"])
    # Back faces read the partner maps (Nx- for Nx+ ...): OIM stays as close to the reference as it is front side up.
    front, _ = _shot(faulty_models.open_sheet(tmp_path), tmp_path, "front", camera=camera)
    assert two_sided["modes"]["oim"]["max_lsb"] <= front["modes"]["oim"]["max_lsb"] + 1.0
    assert two_sided["modes"]["oim"]["rmse_lsb"] <= front["modes"]["oim"]["rmse_lsb"] + 0.1
    assert abs(two_sided["modes"]["reference"]["rmse_lsb"] - front["modes"]["reference"]["rmse_lsb"]) < 0.05


@pytest.mark.parametrize("precision", ["8bit", "16f"])
@pytest.mark.parametrize("strategy", sorted(STRATEGY_NAMES))
def test_two_sided_oim_on_back_faces_equals_the_cpu_model_for_every_strategy(tmp_path, gl_ctx, monkeypatch, strategy, precision):
    """A back face is lit as a front face by the light negated: the partner maps (Nx- where a front
    face reads Nx+; dot3: (-L + 1) / 2 as its light colour). The sheet is seen from behind, so every
    covered pixel is a back face: black one-sided, lit two-sided, and the GPU equals the strategy's
    CPU model (its texels sampled on the CPU, the partners taken where the GPU says a back face is)
    at every pixel (measured 0 LSB), within the same error of the reference as the sheet's front."""
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.core.lighting.precision import PRECISIONS
    from oim.core.lighting.strategies import STRATEGIES
    from oim.core.lighting.strategy_models import emulate_strategy
    from oim.core.metrics import error_metrics
    from oim.core.unwrap.atlas import prepare_atlas
    from oim.gl.bake import bake_oim_maps
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer

    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path / "cache"))
    errors = {}
    for flipped in (False, True):  # the front, then the sheet wound the other way: seen from its back
        folder = tmp_path / ("behind" if flipped else "front")
        folder.mkdir()
        model, atlas = prepare_atlas(load_model(faulty_models.open_sheet(folder, flipped=flipped)))
        maps = bake_oim_maps(gl_ctx, model, 256, atlas.gutter_uv, use_cache=False)
        scene = SceneRenderer(gl_ctx, model, maps, PRECISIONS[precision], "bilinear", (128, 128))
        try:
            for two_sided in (False, True):
                frame = scene.frame(OrbitCamera(pitch_deg=45.0), Lighting((0.3, 0.8, 0.4), two_sided=two_sided, strategy=strategy))
                reference, mask = scene.reference_float(frame)
                image = scene.image(ModeName.OIM, frame)
                back = scene.back_faces(frame)
                assert (back[mask].mean() if two_sided and flipped else back.sum()) == (1.0 if two_sided and flipped else 0)
                normals = scene.cpu_sampled_normal_texels(frame) if STRATEGIES[strategy].rgb_normal_map else None
                model_image = emulate_strategy(STRATEGIES[strategy], frame.plan, scene.cpu_sampled_texels(frame), PRECISIONS[precision],
                                               normal_texels=normals, back_faces=back)
                assert (np.abs(image - model_image)[mask] * 255).max() <= 1e-3, (flipped, two_sided)
                lit = (image[mask].max(axis=-1) > 0.1).mean()
                assert lit > 0.9 if two_sided or not flipped else lit == 0.0, (flipped, two_sided, lit)  # black one-sided from behind
                errors[flipped, two_sided] = error_metrics(image, reference, mask)
        finally:
            scene.release()
    front, behind = errors[False, False], errors[True, True]
    assert behind.max_lsb <= front.max_lsb + 1.0 and behind.rmse_lsb <= front.rmse_lsb + 0.1, (front, behind)


@pytest.mark.parametrize("strategy", ["blend", "dot3", "shader"])
def test_the_probe_of_a_back_face_lit_two_sided_is_the_gpus_pixel(tmp_path, gl_ctx, monkeypatch, strategy):
    """The probe replays a back face on its partner maps (dot3: with the light negated), as the
    passes draw it; it read the front maps there until two-sided reached every strategy."""
    from oim.cli import main

    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path / "cache"))
    sheet, out, (x, y) = faulty_models.open_sheet(tmp_path, flipped=True), tmp_path / "shot", (64, 64)
    assert main(["shot", str(sheet), "--two-sided", "--strategy", strategy, "--pitch", "45", "--light", "0.3,0.8,0.4",
                 "--size", "128x128", "--map-size", "256", "--probe", f"{x},{y}", "--out-dir", str(out)]) == 0
    probe = json.loads((out / "metrics.json").read_text())["probe"]
    pixel = np.asarray(Image.open(out / "oim.png").convert("RGB"))[y, x].astype(float)
    assert probe["covered"] and pixel.max() > 50  # a lit back face
    assert probe["oim"] == pixel.tolist(), (probe["oim"], pixel)


def test_the_note_survives_the_model_cache(tmp_path, monkeypatch):
    from oim.pipeline import model_notes, prepare_model

    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path / "cache"))
    path = faulty_models.inward_sphere(tmp_path)
    first, again = prepare_model(str(path)), prepare_model(str(path))
    assert not first.atlas.cached and again.atlas.cached
    assert model_notes(again) == model_notes(first) and "wound inward" in model_notes(again)[0]
