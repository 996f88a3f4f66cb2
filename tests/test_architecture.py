"""The rooms of app/oim/ and which may import which (docs/architecture.md), read from the source with ast."""

import ast
from pathlib import Path

import pytest

APP = Path(__file__).resolve().parents[1] / "app" / "oim"


def module_name(path: Path) -> str:
    parts = path.relative_to(APP).with_suffix("").parts
    parts = parts[:-1] if parts[-1] == "__init__" else parts
    return ".".join(("oim", *parts))


def imports_of(path: Path) -> set[str]:
    """Every module a file imports, at its top or inside a function (a lazy import is still a dependency)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join([*base, node.module] if node.module else base)
            else:
                target = node.module
            found.add(target)
            found.update(f"{target}.{alias.name}" for alias in node.names)  # `from oim.gl import scene`
    return found


MODULES = {module_name(path): path for path in APP.rglob("*.py")}
GRAPH = {name: {target for target in imports_of(path) if target in MODULES and target != name} for name, path in MODULES.items()}


def test_the_reader_finds_the_imports_it_should():
    assert "oim.core.lighting.passes" in GRAPH["oim.commands.shot"] or any("oim.core" in t for t in GRAPH["oim.commands.shot"])
    assert "oim.cli_options" in GRAPH["oim.cli"]
    assert len(MODULES) > 50


def _under(name: str, room: str) -> bool:
    return name == room or name.startswith(room + ".")


@pytest.mark.parametrize("room, forbidden", [
    ("oim.core", ("oim.gl", "oim.viewer", "oim.commands", "oim.tour", "oim.cli", "moderngl", "moderngl_window", "imgui_bundle", "glfw")),
    ("oim.gl", ("oim.viewer", "oim.commands", "oim.cli", "imgui_bundle", "glfw")),
    ("oim.commands.tour", ("oim.viewer", "imgui_bundle")),
    ("oim.tour", ("oim.viewer", "imgui_bundle")),
    ("oim.session", ("oim.gl", "oim.viewer", "moderngl", "imgui_bundle", "glfw")),  # the viewer's state, GL-free
])
def test_a_room_imports_nothing_of_the_rooms_above_it(room, forbidden):
    breaches = [f"{name} imports {target}" for name, path in MODULES.items() if _under(name, room)
                for target in imports_of(path) if any(_under(target, bad) for bad in forbidden)]
    assert breaches == []


def test_no_import_cycle_between_modules():
    """Tarjan's strongly connected components over the whole import graph, lazy imports included;
    a package's __init__ that names its own modules does not count as a cycle with them."""
    graph = {name: {t for t in targets if not (name != t and _under(t, name) and MODULES[name].name == "__init__.py")}
             for name, targets in GRAPH.items()}
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in graph[node]:
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    assert cycles == []


def test_the_cycle_finder_finds_a_cycle(monkeypatch):
    monkeypatch.setitem(GRAPH, "oim.core.metrics", GRAPH["oim.core.metrics"] | {"oim.cli"})
    monkeypatch.setitem(GRAPH, "oim.cli", GRAPH["oim.cli"] | {"oim.core.metrics"})
    with pytest.raises(AssertionError):
        test_no_import_cycle_between_modules()


MAX_FILE_LINES = 450
MAX_SCRIPT_LINES = 500  # the live page's scripts (web/*.js)
MAX_FUNCTION_LINES = 80


def test_no_source_file_is_too_long():
    limits = {".py": MAX_FILE_LINES, ".js": MAX_SCRIPT_LINES}
    long = {str(path.relative_to(APP)): lines for path in APP.rglob("*") if path.suffix in limits
            and (lines := len(path.read_text().splitlines())) > limits[path.suffix]}
    assert long == {}


def function_lengths(path: Path) -> dict[str, int]:
    """Every function and method of a file, by `Class.name` (nested ones under their parent), and its lines."""
    found = {}

    def visit(node, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = f"{prefix}{child.name}"
                if not isinstance(child, ast.ClassDef):
                    found[name] = child.end_lineno - child.lineno + 1
                visit(child, f"{name}.")
            else:
                visit(child, prefix)

    visit(ast.parse(path.read_text(), str(path)), "")
    return found


def test_the_function_reader_counts_a_function_s_lines(tmp_path):
    source = tmp_path / "m.py"
    source.write_text("class A:\n    def f(self):\n        def g():\n            pass\n        return 1\n\n\ndef h():\n    pass\n")
    assert function_lengths(source) == {"A.f": 4, "A.f.g": 2, "h": 2}


def test_no_function_is_over_80_lines():
    long = {f"{path.relative_to(APP)}:{name}": lines for path in APP.rglob("*.py")
            for name, lines in function_lengths(path).items() if lines > MAX_FUNCTION_LINES}
    assert long == {}
