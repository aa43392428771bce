"""The layout is a contract (docs/architecture.md): each folder of
drake_flex is one layer, a layer imports only the layers below it, no
module imports itself through others (no cycles), models/ imports none of
Drake's systems framework, and compiled/ knows no arm, law or scenario.
Read from grimp's graph of the package's own imports (function-level ones
included; imports under TYPE_CHECKING are for type checkers only)."""

import ast
from pathlib import Path

import grimp
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "drake_flex"

# top first; the names in one Layer are independent of each other
LAYERS = (
    ("drake_flex.thesis",),
    ("drake_flex.app", "drake_flex.envs"),
    ("drake_flex.identify",),
    ("drake_flex.analysis",),
    ("drake_flex.run",),
    ("drake_flex.simulate", "drake_flex.diagram"),
    ("drake_flex.diagram_reference", "drake_flex.diagram_prescribed"),
    ("drake_flex.linearize", "drake_flex.metrics"),
    ("drake_flex.scenario",),
    ("drake_flex.kinds",),
    ("drake_flex.systems", "drake_flex.compiled"),
    ("drake_flex.models",),
    ("drake_flex.base",),
)
FORBIDDEN = {  # beyond the layers: what a layer must not know at all
    "drake_flex.compiled": ("drake_flex.models", "drake_flex.systems"),
}


def illegal_imports(graph: grimp.ImportGraph) -> list[str]:
    """Every import that breaks the layers, or the FORBIDDEN pairs."""
    layers = [grimp.Layer(*names) for names in LAYERS]
    found = []
    for dep in graph.find_illegal_dependencies_for_layers(layers=layers):
        for route in dep.routes:
            found.append(f"{dep.importer} -> {dep.imported}: "
                         f"{sorted(route.heads)[0]} -> ... -> "
                         f"{sorted(route.tails)[0]}")
    for importer, banned in FORBIDDEN.items():
        for imported in banned:
            if graph.chain_exists(importer, imported, as_packages=True):
                chain = graph.find_shortest_chain(importer, imported,
                                                  as_packages=True)
                found.append(f"{importer} knows {imported}: "
                             + " -> ".join(chain or ()))
    return sorted(found)


def cycles(graph: grimp.ImportGraph) -> list[list[str]]:
    """The groups of modules that import each other (strongly connected
    components of more than one module; Tarjan's algorithm)."""
    edges = {m: sorted(graph.find_modules_directly_imported_by(m))
             for m in graph.modules}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(edges[root]))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(edges.get(w, ()))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                group = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    group.append(w)
                    if w == v:
                        break
                if len(group) > 1:
                    found.append(sorted(group))
    return found


def package_graph() -> grimp.ImportGraph:
    """The package's imports, the root's left out: the front door imports
    its public names' modules lazily, and the root is no layer."""
    graph = grimp.build_graph("drake_flex", exclude_type_checking_imports=True,
                              cache_dir=None)
    for imported in graph.find_modules_directly_imported_by("drake_flex"):
        graph.remove_import(importer="drake_flex", imported=imported)
    return graph


@pytest.fixture(scope="module")
def graph() -> grimp.ImportGraph:
    return package_graph()


def test_each_layer_imports_only_the_layers_below_it(graph):
    assert illegal_imports(graph) == []


def test_no_module_imports_itself_through_others(graph):
    assert cycles(graph) == []


def test_the_models_import_no_drake_systems_framework():
    offending = []
    for path in sorted((PACKAGE / "models").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            offending += [f"{path.name}: {n}" for n in names
                          if n.startswith(("pydrake.systems",
                                           "pydrake.multibody"))]
    assert offending == []


def test_every_module_is_in_a_layer(graph):
    layered = [name for names in LAYERS for name in names]
    loose = [m for m in graph.modules if m != "drake_flex" and not any(
        m == name or m.startswith(name + ".") for name in layered)]
    assert loose == []


def test_the_contract_catches_a_planted_upward_import(graph):
    # a model importing a command line, a backend importing a law, and a
    # cycle: each is found (the checks above can fail)
    graph.add_import(importer="drake_flex.models.beam",
                     imported="drake_flex.app.cli")
    graph.add_import(importer="drake_flex.compiled.tracing",
                     imported="drake_flex.systems.controllers.pd")
    graph.add_import(importer="drake_flex.base.errors",
                     imported="drake_flex.base.lazy")
    graph.add_import(importer="drake_flex.base.lazy",
                     imported="drake_flex.base.errors")
    try:
        found = illegal_imports(graph)
        assert any(f.startswith("drake_flex.models -> drake_flex.app")
                   for f in found), found
        assert any("drake_flex.compiled knows drake_flex.systems" in f
                   for f in found), found
        assert ["drake_flex.base.errors", "drake_flex.base.lazy"] in \
            cycles(graph)
    finally:
        graph.remove_import(importer="drake_flex.models.beam",
                            imported="drake_flex.app.cli")
        graph.remove_import(importer="drake_flex.compiled.tracing",
                            imported="drake_flex.systems.controllers.pd")
        graph.remove_import(importer="drake_flex.base.errors",
                            imported="drake_flex.base.lazy")
        graph.remove_import(importer="drake_flex.base.lazy",
                            imported="drake_flex.base.errors")


BEGIN, END = "<!-- layers: begin -->", "<!-- layers: end -->"
ARCHITECTURE = PACKAGE.parent / "docs" / "architecture.md"


def _layer_of(module: str) -> str | None:
    for names in LAYERS:
        for name in names:
            if module == name or module.startswith(name + "."):
                return name
    return None


def drawing(graph: grimp.ImportGraph) -> str:
    """The layers as a Mermaid flowchart, top to bottom, with an arrow
    for each layer that imports another directly (from the graph)."""
    uses: set[tuple[str, str]] = set()
    for importer in graph.modules:
        a = _layer_of(importer)
        for imported in graph.find_modules_directly_imported_by(importer):
            b = _layer_of(imported)
            if a and b and a != b:
                uses.add((a, b))
    short = {name: name.removeprefix("drake_flex.") for names in LAYERS
             for name in names}
    lines = ["```mermaid", "flowchart TD"]
    for names in LAYERS:
        for name in names:
            lines.append(f"    {short[name]}[\"{short[name]}\"]")
    for a, b in sorted(uses):
        lines.append(f"    {short[a]} --> {short[b]}")
    lines.append("```")
    return "\n".join(lines)


def test_the_architecture_page_draws_the_layers_as_they_are(graph):
    text = ARCHITECTURE.read_text()
    drawn = text[text.index(BEGIN) + len(BEGIN):text.index(END)].strip()
    assert drawn == drawing(graph), \
        "docs/architecture.md is stale: python tests/test_layers.py"


if __name__ == "__main__":  # write the drawing into docs/architecture.md
    current = package_graph()
    text = ARCHITECTURE.read_text()
    head, rest = text.split(BEGIN)
    _, tail = rest.split(END)
    ARCHITECTURE.write_text(f"{head}{BEGIN}\n{drawing(current)}\n{END}{tail}")
