"""The package stays readable: no class over 300 lines and no function over 60 lines
(a class that grows past that is several things; split it by physical part)."""
import ast

from conftest import ROOT


def test_no_class_over_300_lines_and_no_function_over_60():
    long = []
    for path in sorted((ROOT / "pantoexu").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
                limit = 300 if isinstance(node, ast.ClassDef) else 60
                if node.end_lineno - node.lineno + 1 > limit:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}")
    assert not long, long
