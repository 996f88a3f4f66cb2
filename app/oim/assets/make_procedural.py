"""Make the procedural test models: coarse meshes whose lighting varies faster than their geometry.

Both store analytic normals, so the only difference between per-vertex and per-pixel lighting on
them is where the lighting is evaluated, which is what OIM is about.

- noisy_sphere.ply: icosphere (1,280 triangles) displaced by a sum of sinusoids; analytic normals.
- ridged_torus.obj: 72 x 24 torus whose tube radius carries 30 ridges around the ring, about
  2.4 segments per ridge, so Gouraud shading aliases badly; analytic normals and its own (u, v).
- coarse_sphere.obj: icosphere of one subdivision (42 vertices, 80 triangles), exact normals: a
  specular highlight there falls between vertices (per-vertex lighting smears and loses it).

Usage:  python assets/make_procedural.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).parent


def noisy_sphere(subdivisions: int = 3, seed: int = 7) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sphere r(u) = 1 + sum_k a_k sin(w_k d_k.u + phi_k); returns positions, normals, faces."""
    rng = np.random.default_rng(seed)
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    unit = np.asarray(sphere.vertices, dtype=np.float64)
    directions = rng.normal(size=(6, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    frequency = rng.uniform(3.0, 6.0, size=6)
    phase = rng.uniform(0, 2 * np.pi, size=6)
    amplitude = 0.05 / np.arange(1, 7) ** 0.5
    argument = unit @ directions.T * frequency + phase  # (V, 6)
    radius = 1.0 + (amplitude * np.sin(argument)).sum(axis=1)
    grad_f = (amplitude * frequency * np.cos(argument)) @ directions  # gradient of f in R^3
    tangential = grad_f - (grad_f * unit).sum(axis=1, keepdims=True) * unit
    # Implicit surface G(p) = |p| - r(p/|p|): grad G = u - (I - u u^T) grad f / |p|.
    normals = unit - tangential / radius[:, None]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return unit * radius[:, None], normals, np.asarray(sphere.faces)


def ridged_torus(
    segments: int = 72, sides: int = 24, ridges: int = 30, ring: float = 1.0, tube: float = 0.35, height: float = 0.04
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Torus with tube radius tube + height sin(ridges u); returns positions, normals, uvs, faces.

    The seam vertices are duplicated so that (u, v) in [0, 1]^2 is a valid atlas of its own.
    """

    def surface(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        rho = tube + height * np.sin(ridges * u)
        return np.stack([(ring + rho * np.cos(v)) * np.cos(u), (ring + rho * np.cos(v)) * np.sin(u), rho * np.sin(v)], -1)

    s, t = np.meshgrid(np.linspace(0, 1, segments + 1), np.linspace(0, 1, sides + 1), indexing="ij")
    u, v = 2 * np.pi * s.ravel(), 2 * np.pi * t.ravel()
    step = 1e-6  # central differences of an analytic surface: error ~1e-12, far below 8-bit
    du = (surface(u + step, v) - surface(u - step, v)) / (2 * step)
    dv = (surface(u, v + step) - surface(u, v - step)) / (2 * step)
    normals = np.cross(du, dv)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    index = np.arange((segments + 1) * (sides + 1)).reshape(segments + 1, sides + 1)
    a, b, c, d = index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    uvs = np.stack([s.ravel(), t.ravel()], -1)
    return surface(u, v), normals, uvs, faces


def write_coarse_sphere(path: Path) -> None:
    sphere = trimesh.creation.icosphere(subdivisions=1)
    unit = np.asarray(sphere.vertices, dtype=np.float64)
    unit /= np.linalg.norm(unit, axis=1, keepdims=True)
    lines = [f"# {path.name}: made by assets/make_procedural.py (icosphere, one subdivision, exact normals)"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in unit]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in unit]
    lines += ["f " + " ".join(f"{i + 1}//{i + 1}" for i in face) for face in sphere.faces]
    path.write_text("\n".join(lines) + "\n")


def write_obj(path: Path, positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, faces: np.ndarray) -> None:
    lines = [f"# {path.name}: made by assets/make_procedural.py"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in positions]
    lines += [f"vt {x:.6f} {y:.6f}" for x, y in uvs]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in normals]
    lines += ["f " + " ".join(f"{i + 1}/{i + 1}/{i + 1}" for i in face) for face in faces]
    path.write_text("\n".join(lines) + "\n")


def main() -> None:
    positions, normals, faces = noisy_sphere()
    sphere = trimesh.Trimesh(positions, faces, vertex_normals=normals, process=False)
    ply = trimesh.exchange.ply.export_ply(sphere, encoding="binary", vertex_normal=True, include_attributes=False)
    (HERE / "noisy_sphere.ply").write_bytes(ply)
    write_obj(HERE / "ridged_torus.obj", *ridged_torus())
    write_coarse_sphere(HERE / "coarse_sphere.obj")
    print("wrote noisy_sphere.ply, ridged_torus.obj and coarse_sphere.obj")


if __name__ == "__main__":
    main()
