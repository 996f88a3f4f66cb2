"""How a model file becomes the model the maps are baked for, as one value: the command line builds
it once (cli.model_options) and `prepare_model` and the cache key read it (GL-free)."""

from __future__ import annotations

from dataclasses import dataclass

from oim import defaults
from oim.core.mesh.declared_sizes import LoadLimits


@dataclass(frozen=True)
class ModelOptions:
    """--max-faces, --max-file-mb, --max-texture-size, --unwrap-timeout, --simplify, --crease.

    max_faces, simplify and crease_deg change the prepared model, so they are its cache key's
    (`key_parts`); the file and texture limits only refuse a file, and the timeout only decides
    whether an unwrap that took long is kept (a grid atlas after a timeout is not cached)."""

    max_faces: int = defaults.MAX_FACES
    unwrap_timeout_s: float | None = defaults.UNWRAP_TIMEOUT_S  # None: no limit (a tour's, a benchmark's load)
    simplify: int | None = None  # decimate to about this many faces; bake the maps from the original
    crease_deg: float = defaults.CREASE_DEG  # computed normals split where faces meet at more than this
    max_file_mb: float = defaults.MAX_FILE_MB
    max_texture_size: int = defaults.MAX_TEXTURE_SIZE  # pixels a side of a base-colour texture

    @property
    def limits(self) -> LoadLimits:
        """What the loader checks a file against before it allocates anything."""
        return LoadLimits(self.max_faces, self.max_file_mb, self.max_texture_size)

    @property
    def key_parts(self) -> tuple[int, int | None, float]:
        """The options the prepared model depends on, in the order the cache key has always had them."""
        return self.max_faces, self.simplify, float(self.crease_deg)
DEFAULT_MODEL_OPTIONS = ModelOptions()  # what a call that names none prepares with (the viewer's unwrap timeout)
UNTIMED = ModelOptions(unwrap_timeout_s=None)  # shot, bake, bench: no unwrap time limit, one picture on a busy machine and an idle one
