"""The GLSL programs, one file each (package data of oim: found with importlib.resources)."""
