"""What is wrong with a file a parser refused, or read as nothing, said in the format's own terms.

trimesh reports a bad OFF as "not enough values to unpack" and a text file renamed .obj as a
scene with no geometry: true of its code, not of the user's file. These look at the file itself
and name the line or the rule it breaks. GL-free; each returns None when it finds nothing to say.
"""

from __future__ import annotations

import re
from pathlib import Path

_TEXT_BYTES = 1 << 20  # enough of a text model to find its first problem

# Python's own words, which describe the parser's code, not the file: replaced by a plain sentence.
_INTERNAL = re.compile(r"unpack|invalid literal|could not convert|reshape|inhomogeneous|out of bounds|index \d+ is|"
                       r"object has no attribute|not subscriptable|unsupported operand|NoneType|list index|string index|"
                       r"buffer size must be|multiple of element size")


def describe_parse_error(error: Exception) -> str:
    """The parser's message without Python's exception name; Python's own wording (a failed
    unpack, a bad int literal) becomes what it means for the file."""
    text = str(error).strip().splitlines()[0] if str(error).strip() else ""
    text = re.sub(r"^[A-Z]\w*(Error|Exception): ", "", text)  # a library's own class name in its message
    if not text or isinstance(error, KeyError) or _INTERNAL.search(text):  # a KeyError's text is only the missing key
        return "its contents do not follow the format"
    return text


def gltf_problem(path: Path, file_type: str) -> str | None:
    """What makes a file no glTF: a .glb without the binary header, a .gltf that is not JSON or has no 'asset'."""
    import json

    with path.open("rb") as stream:
        head = stream.read(_TEXT_BYTES)
    if file_type == "glb":
        return None if head[:4] == b"glTF" else "it does not begin with glTF's binary header ('glTF')"
    try:
        document = json.loads(head.decode("utf-8"))
    except UnicodeDecodeError:
        return "its text is not UTF-8 (a .gltf file is JSON)"
    except json.JSONDecodeError as error:
        return f"its text is not JSON ({error.msg} at line {error.lineno}, column {error.colno})"
    if not isinstance(document, dict) or not isinstance(document.get("asset"), dict):
        return "its JSON has no 'asset' object, which every glTF document has"
    return None


def off_problem(path: Path) -> str | None:
    """The first line of an OFF file that breaks the format: "line 3: a vertex needs 3 numbers, found 2"."""
    with path.open("rb") as stream:
        raw = stream.read(_TEXT_BYTES)
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError:
        return "its text is not ASCII (an OFF file is text)"
    lines = [(number, line.split("#")[0].split()) for number, line in enumerate(text.splitlines(), 1)]
    lines = [(number, words) for number, words in lines if words]
    if not lines:
        return "it has no text"
    number, words = lines[0]
    if not words[0].endswith("OFF"):
        return f"line {number}: it begins with '{words[0][:20]}', not 'OFF'"
    counts = words[1:]
    rest = lines[1:]
    if not counts:
        if not rest:
            return "it ends after 'OFF', with no line of vertex and face counts"
        number, counts = rest[0]
        rest = rest[1:]
    if len(counts) < 2 or not all(word.isdigit() for word in counts[:3]):
        return f"line {number}: the counts line needs 'VERTICES FACES [EDGES]' as whole numbers, found '{' '.join(counts)[:40]}'"
    vertices, faces = int(counts[0]), int(counts[1])
    for index, (number, words) in enumerate(rest[:vertices]):
        if len(words) < 3 or not all(_is_number(word) for word in words[:3]):
            return f"line {number}: vertex {index} needs 3 numbers, found '{' '.join(words)[:40]}'"
    if len(rest) < vertices and len(raw) < _TEXT_BYTES:
        return f"it declares {vertices:,} vertices and has {len(rest):,} lines after the counts"
    for index, (number, words) in enumerate(rest[vertices:vertices + faces]):
        if not words[0].isdigit() or len(words) < 1 + int(words[0]) or not all(word.isdigit() for word in words[1:1 + int(words[0])]):
            return f"line {number}: face {index} needs a corner count and that many vertex indices, found '{' '.join(words)[:40]}'"
        if int(words[0]) < 3:
            return f"line {number}: face {index} has {words[0]} corners (a face needs 3 or more)"
    if len(rest) < vertices + faces and len(raw) < _TEXT_BYTES:
        return f"it declares {faces:,} faces and has {max(0, len(rest) - vertices):,} lines for them"
    return None


def no_faces_problem(path: Path, file_type: str) -> str | None:
    """Why a file read as a scene without faces is not a model of that format at all (a text file
    renamed .obj or .stl); None when it is one, only without faces (a point cloud)."""
    with path.open("rb") as stream:
        head = stream.read(_TEXT_BYTES)
    size = path.stat().st_size
    if file_type == "obj":
        if not re.search(rb"^\s*(v|f)\s", head, re.MULTILINE):
            return "not a valid .obj file (it has no 'v' vertex or 'f' face lines; is it an OBJ?)"
    elif file_type == "stl":
        ascii_stl = head.lstrip().lower().startswith(b"solid") and b"facet" in head
        count = int.from_bytes(head[80:84], "little") if len(head) >= 84 else -1
        if not ascii_stl and 84 + 50 * count != size:
            return (f"not a valid .stl file (neither ASCII STL, which begins 'solid' and lists facets, nor binary STL, "
                    f"84 + 50 bytes per triangle; this one is {size:,} bytes)")
    elif file_type == "off" and (problem := off_problem(path)) is not None:
        return f"not a valid .off file ({problem})"
    return None


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True
