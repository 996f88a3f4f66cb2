"""The bundled models and the tour (package data of oim: found with importlib.resources)."""
