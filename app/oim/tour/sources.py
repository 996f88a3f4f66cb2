"""The tour's sources: every extension, date and attribution the steps state, with where it is written.

The page (`oim tour`) ends with a Sources section made from SOURCES, and each step lists the
sources its own text names (a source is cited where one of its `cites` strings appears in the
step's text, equation or Try it). tests/test_tour_sources.py checks that every extension name the
tour mentions has an entry here and that every entry links the OpenGL registry or the paper.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

REGISTRY = "https://registry.khronos.org/OpenGL"


@dataclass(frozen=True)
class Source:
    key: str  # the anchor on the page: #source-KEY
    text: str  # what it is, with its date
    url: str
    cites: tuple[str, ...]  # strings in a step that cite it


def _extension(name: str, what: str, *also: str) -> Source:
    vendor = name.split("_", 1)[0]
    return Source(name.lower(), f"{name}: {what}", f"{REGISTRY}/extensions/{vendor}/{name}.txt", (name, *also))


SOURCES: tuple[Source, ...] = (
    Source("everitt-oim", "Cass Everitt, Orthogonal Illumination Maps (1999): the technique, its six clamped maps, the "
           "additive-first order, and the terrain demo of eight passes", "https://www.opengl.org/archives/resources/features/oim/",
           ("Orthogonal Illumination Maps", "Everitt", "the paper", "Equation 3", "The original demo")),
    Source("blinn-1978", "James F. Blinn, Simulation of Wrinkled Surfaces, SIGGRAPH 1978: bump mapping perturbs the normal by a texture",
           "https://doi.org/10.1145/800248.507101", ("Blinn",)),
    Source("peercy-1997", "Mark Peercy, John Airey, Brian Cabral, Efficient Bump Mapping Hardware, SIGGRAPH 1997: tangent-space "
           "vectors interpolated per vertex and a perturbed normal map", "https://doi.org/10.1145/258734.258873", ("Peercy",)),
    Source("kilgard-2000", "Mark J. Kilgard, A Practical and Robust Bump-mapping Technique for Today's GPUs, GDC 2000 (NVIDIA): "
           "cube-map normalisation and register combiners on the GeForce 256", "https://core.ac.uk/display/21347556", ("Kilgard",)),
    Source("siggraph-1999-course", "David Blythe, Tom McReynolds et al., Advanced Graphics Programming Techniques Using OpenGL, "
           "SIGGRAPH 1999 course notes: emboss bump mapping (texture coordinates shifted per vertex), the accumulation buffer "
           "'probably slow'", "https://www.opengl.org/archives/resources/code/samples/sig99/advanced99/notes/notes.html",
           ("SIGGRAPH", "emboss")),
    Source("gl-1.0", "The OpenGL Graphics System, version 1.0 (1992; this text the revision of 1 July 1994): the accumulation "
           "buffer, glAccum, GL_RETURN",
           f"{REGISTRY}/specs/gl/glspec10.pdf", ("glAccum", "OpenGL 1.0", "accumulation buffer")),
    Source("gl-1.2", "The OpenGL Graphics System, version 1.2.1 (1.2 of 1998; 1.2.1 of 1999), section 3.6.2, The Imaging Subset: "
           "operations 'only made available in GL implementations which incorporate the optional imaging subset', BlendEquation "
           "among them", f"{REGISTRY}/specs/gl/glspec121.pdf", ("OpenGL 1.2",)),
    Source("gl-1.4", "The OpenGL Graphics System, version 1.4 (2002), appendix G.3, Changes to the Imaging Subset: BlendEquation "
           "and BlendColor now supported in every implementation",
           f"{REGISTRY}/specs/gl/glspec14.pdf", ("OpenGL 1.4",)),
    # ARB_imaging has no extension text of its own in the registry: the OpenGL 1.2 specification defines the imaging subset (3.6.2).
    Source("arb_imaging", "ARB_imaging: the imaging subset of OpenGL 1.2 (1998), optional for an implementation, blend equations "
           "among it; defined in the 1.2.1 specification", f"{REGISTRY}/specs/gl/glspec121.pdf", ("ARB_imaging", "imaging subset")),
    _extension("EXT_blend_subtract", "1995 (its text's date): glBlendEquationEXT with FUNC_SUBTRACT and FUNC_REVERSE_SUBTRACT",
               "REVERSE_SUBTRACT"),
    _extension("ARB_multitexture", "approved by the ARB in 1998: several texture units in one pass; it binds maps, its "
               "texture environments (MODULATE, ADD of OpenGL 1.x) do not weight and sum signed terms"),
    _extension("NV_register_combiners", "NVIDIA, 1999 (its copyright's first year), GeForce 256: signed arithmetic, dot "
               "products per pixel", "register combiners"),
    _extension("NV_texture_env_combine4", "NVIDIA, 1999 (its copyright's first year): A x B + C x D in one texture stage"),
    _extension("EXT_texture_env_combine", "combine functions per texture stage; status 'Shipping (NVIDIA, ATI)', no date in "
               "its text"),
    _extension("ARB_texture_env_combine", "combine functions per texture stage, approved by the ARB on 16 February 2001 "
               "(core in 1.3)"),
    _extension("EXT_texture_env_dot3", "ATI, 2000 (its copyright): DOT3_RGB, 4((r - .5)(r' - .5) + ...) per pixel", "DOT3"),
    _extension("ARB_texture_env_dot3", "approved by the ARB on 16 February 2001: the same DOT3 as an ARB extension"),
    Source("mesa-accum", "Mesa, src/mesa/main/config.h: ACCUM_BITS, the bits of each accumulation-buffer channel, 16 (signed); "
           "the depth app/oim/core/lighting/strategies.py models", "https://gitlab.freedesktop.org/mesa/mesa", ("Mesa",)),
)

# An extension's name as the tour writes it: a vendor prefix, then lower case (GL_ARB_... too).
EXTENSION = re.compile(r"\b(?:GL_)?((?:ARB|EXT|NV|ATI|SGIS|SGIX|SGI|HP|IBM|KHR|OES|APPLE|MESA)_[a-z][a-z0-9_]*)\b")


def extensions_named(text: str) -> set[str]:
    return set(EXTENSION.findall(text))


def cited_by(text: str) -> list[Source]:
    """The sources a step's text cites, in the order of SOURCES."""
    return [source for source in SOURCES if any(cite in text for cite in source.cites)]
