"""The house's import rules (docs/architecture.md), read from every module's own imports.

Data flows one way, image -> facts -> inference -> knowledge base -> answers, so:
perception never imports the knowledge-based system or experta; the knowledge base never
imports perception or the engine; the contract between them imports only the standard
library; answering from the knowledge base loads no image processing, no rule engine and no
SQLAlchemy at import time. Imports inside functions count for the first three rules (they
run on some path); the fourth is about what importing costs, so it follows module-level
imports only (``cogmap ask``'s whole process is checked in tests/test_build_ask.py).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("cognitive_map", "perception", "kbs")

#: The contract every layer shares (plain dataclasses of the plan's facts).
CONTRACT = "cognitive_map"
ENGINE = ("kbs.engine", "kbs.rulebase", "kbs.routing", "kbs.trace", "kbs.explain",
          "kbs._experta", "experta")
HEAVY = ("cv2", "scipy", "experta", "sqlalchemy", "numpy", "kbs.engine", "kbs._experta",
         "perception.pipeline")
#: What answering a question from the knowledge base imports first.
ANSWERING = ("kbs.store", "kbs.questions", "kbs.answering", "kbs.commands.ask", "kbs.answer",
             "kbs.names")


def module_name(path: Path, root: Path = ROOT) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root: Path = ROOT) -> dict[str, Path]:
    return {module_name(p, root): p
            for pkg in PACKAGES for p in sorted((root / pkg).rglob("*.py"))}


def imports(path: Path, root: Path = ROOT, *,
            top_level_only: bool = False) -> list[tuple[str, int]]:
    """``(absolute module name, line)`` of every import in ``path`` (``from a import b``
    gives ``a`` and ``a.b``, as b may be a module); relative imports resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    me = module_name(path, root)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    out = []
    for node in nodes:
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            out.append((base, node.lineno))
            out += [(f"{base}.{a.name}", node.lineno) for a in node.names if a.name != "*"]
    return out


def under(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def breaches(owners, forbidden, root: Path = ROOT) -> list[str]:
    """``file:line imports X`` for every import of a forbidden module by a module under
    ``owners``, anywhere in the file (a lazy import inside a function counts)."""
    out = []
    for name, path in modules(root).items():
        if not under(name, owners):
            continue
        for imp, line in imports(path, root):
            if under(imp, forbidden):
                out.append(f"{path.relative_to(root)}:{line} imports {imp}")
    return out


def loaded_at_import(start, root: Path = ROOT) -> dict[str, str]:
    """Every module importing ``start`` loads through module-level imports, each with the
    chain that loads it (a module's packages' ``__init__`` included)."""
    mods = modules(root)
    chain = {m: m for m in start}
    todo = list(start)
    while todo:
        m = todo.pop()
        if m not in mods:
            continue
        for imp, _ in imports(mods[m], root, top_level_only=True):
            parts = imp.split(".")
            for i in range(1, len(parts) + 1):
                target = ".".join(parts[:i])
                if target in chain or (target not in mods and i < len(parts)):
                    continue
                chain[target] = f"{chain[m]} -> {target}"
                todo.append(target)
    return chain


def test_perception_never_imports_the_knowledge_based_system_or_experta():
    assert breaches(["perception"], ["kbs", "experta"]) == []


def test_the_knowledge_base_never_imports_perception_or_the_engine():
    assert breaches(["kbs.store", "kbs.models", "kbs.migrations"],
                    ["perception", *ENGINE, "cv2", "scipy", "kbs.commands", "kbs.web"]) == []


def test_the_contract_imports_only_the_standard_library():
    path = modules()[CONTRACT]
    foreign = [f"{imp} (line {line})" for imp, line in imports(path)
               if imp.split(".")[0] not in sys.stdlib_module_names | {"__future__"}]
    assert foreign == []


def test_answering_from_the_knowledge_base_loads_nothing_heavy_at_import():
    loaded = loaded_at_import(ANSWERING)
    assert "kbs.store.reads" in loaded and "kbs.questions" in loaded  # the walk went deep
    assert [how for m, how in loaded.items() if under(m, HEAVY)] == []


def test_the_checks_see_lazy_imports_and_import_chains(tmp_path):
    # the checker itself, on a tree of its own
    (tmp_path / "perception").mkdir()
    (tmp_path / "kbs").mkdir()
    (tmp_path / "perception" / "__init__.py").write_text("")
    (tmp_path / "perception" / "probe.py").write_text(
        "def f():\n    from kbs.store import Store\n    return Store\n")
    (tmp_path / "kbs" / "__init__.py").write_text("")
    (tmp_path / "kbs" / "ask.py").write_text("from . import light\n")
    (tmp_path / "kbs" / "light.py").write_text("import json\nfrom kbs.deep import x\n")
    (tmp_path / "kbs" / "deep.py").write_text("import numpy as np\nx = 1\n")
    assert breaches(["perception"], ["kbs"], root=tmp_path) == [
        "perception/probe.py:2 imports kbs.store", "perception/probe.py:2 imports kbs.store.Store"]
    loaded = loaded_at_import(["kbs.ask"], root=tmp_path)
    assert loaded["numpy"] == "kbs.ask -> kbs.light -> kbs.deep -> numpy"
