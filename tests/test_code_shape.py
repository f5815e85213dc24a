"""The package stays readable: no module over 600 lines, no class over 300 and no function
over 60 (a class that grows past that is several things; split it by physical part), and
no import circle."""
import ast

from conftest import ROOT


def test_no_module_over_600_lines():
    long = [f"{p.relative_to(ROOT)}: {n}" for p in sorted((ROOT / "pantoexu").rglob("*.py"))
            if (n := len(p.read_text().splitlines())) > 600]
    assert not long, long


def test_no_class_over_300_lines_and_no_function_over_60():
    long = []
    for path in sorted((ROOT / "pantoexu").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
                limit = 300 if isinstance(node, ast.ClassDef) else 60
                if node.end_lineno - node.lineno + 1 > limit:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}")
    assert not long, long


def _package_imports() -> dict[str, set[str]]:
    """Each pantoexu module's imports of other pantoexu modules, at module level and inside
    functions alike (`from . import x` of a module x is that module; of a name, the package)."""
    import importlib.util

    modules = {}
    for path in sorted((ROOT / "pantoexu").rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        modules[".".join(parts)] = (path, rel.name == "__init__")
    graph = {}
    for name, (path, is_pkg) in modules.items():
        package = name if is_pkg else name.rpartition(".")[0]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = importlib.util.resolve_name("." * node.level + (node.module or ""), package)
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    deps.add(sub if sub in modules else base)
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("pantoexu"):
                deps.add(node.module if node.module in modules else node.module.rpartition(".")[0])
        graph[name] = {d for d in deps if d in modules and d != name}
    return graph


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def connect(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))
    for v in sorted(graph):
        if v not in index:
            connect(v)
    return out


def test_no_import_circle():
    """No module imports, directly or through others, one that imports it back: at module
    level or inside a function (a deferred import is still a circle in the design)."""
    assert not _circles(_package_imports())
