"""The orbit camera shared by every render mode, for a model inside the unit sphere."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from oim.defaults import CAMERA_PITCH_DEG, CAMERA_YAW_DEG
from oim.glm import glm


@dataclass(frozen=True)
class OrbitCamera:
    yaw_deg: float = CAMERA_YAW_DEG  # around +Y; 0 looks from +Z down -Z
    pitch_deg: float = CAMERA_PITCH_DEG  # above the horizon
    distance_scale: float = 1.0  # 1 frames the unit sphere with a small margin
    fov_deg: float = 30.0
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def distance(self) -> float:
        return self.distance_scale * 1.1 / math.sin(math.radians(self.fov_deg) / 2)

    def eye(self) -> glm.vec3:
        yaw, pitch = math.radians(self.yaw_deg), math.radians(self.pitch_deg)
        offset = glm.vec3(math.sin(yaw) * math.cos(pitch), math.sin(pitch), math.cos(yaw) * math.cos(pitch))
        return glm.vec3(self.target) + self.distance * offset

    def view(self) -> glm.mat4:
        return glm.lookAt(self.eye(), glm.vec3(self.target), glm.vec3(0, 1, 0))

    def projection(self, aspect: float) -> glm.mat4:
        """fov_deg is the field of view across the narrower side, so the model fits a tall pane too."""
        # Near and far hug the unit sphere, so depth precision is spent on the model.
        near = max(self.distance - 1.5, 0.01)
        half = math.radians(self.fov_deg) / 2
        vertical = 2 * math.atan(math.tan(half) / aspect) if aspect < 1 else 2 * half
        return glm.perspective(vertical, aspect, near, self.distance + 1.5)

    def model_view_projection(self, aspect: float) -> glm.mat4:
        return self.projection(aspect) * self.view()  # type: ignore[return-value]  # pyglm's stubs type mat4 * mat4 as mat4x2

    def orbited(self, d_yaw: float, d_pitch: float) -> OrbitCamera:
        return replace(self, yaw_deg=self.yaw_deg + d_yaw, pitch_deg=max(-89.0, min(89.0, self.pitch_deg + d_pitch)))
