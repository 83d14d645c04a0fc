"""The package's shape: no import cycle between its modules (lazy imports inside functions count), and no
command-line parsing outside the CLI (every entry point is an `spsph` subcommand)."""

from __future__ import annotations

import ast
from pathlib import Path

PIPELINES = Path(__file__).resolve().parents[2] / "pipelines"
PACKAGE = PIPELINES / "spsph"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PIPELINES).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports anywhere in its text (a package's __init__ counts as itself)."""
    modules = {module_name(path): path for path in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        imported = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = package.split(".")[: len(package.split(".")) - max(0, node.level - 1)] if node.level else []
                target = ".".join(base + ([node.module] if node.module else [])) if node.level else node.module
                for alias in node.names:
                    imported.add(f"{target}.{alias.name}" if f"{target}.{alias.name}" in modules else target)
            elif isinstance(node, ast.Import):
                imported.update(alias.name for alias in node.names)
        graph[name] = {module for module in imported if module in modules and module != name}
    return graph


def test_no_import_cycle():
    graph = import_graph()
    cycles, state, stack = [], {}, []

    def visit(module: str) -> None:
        state[module] = "open"
        stack.append(module)
        for imported in sorted(graph[module]):
            if state.get(imported) == "open":
                cycles.append(" -> ".join(stack[stack.index(imported):] + [imported]))
            elif imported not in state:
                visit(imported)
        stack.pop()
        state[module] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module)
    assert len(graph) > 30 and not cycles, cycles


def test_only_the_cli_parses_a_command_line():
    parsers = []
    for path in PACKAGE.rglob("*.py"):
        text = path.read_text()
        if path.name != "cli.py" and ("argparse" in text or "sys.argv" in text or "__main__" in text):
            parsers.append(str(path.relative_to(PIPELINES)))
    assert not parsers, f"command lines parsed outside spsph/cli.py: {parsers}"
