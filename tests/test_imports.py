"""No import circles in hlpm_lammps (issue 21, item 5): the module import graph, read from the
source with ast (imports inside functions counted), has no cycle."""

import ast
from pathlib import Path

import hlpm_lammps

ROOT = Path(hlpm_lammps.__file__).parent


def modules():
    """{dotted module name: (path, whether it is a package's __init__)} of every module of the package."""
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        package = parts[-1] == "__init__"
        out[".".join(parts[:-1] if package else parts)] = (path, package)
    return out


def import_graph():
    """{module: set of the package's modules it imports}, every import statement of its source
    (module level, inside functions and classes alike)."""
    mods = modules()
    graph = {}
    for name, (path, package) in mods.items():
        here = name if package else name.rpartition(".")[0]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name in mods}
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here.split(".")[: len(here.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module
                for a in node.names:  # from P import m: the submodule m when there is one, else P itself
                    sub = f"{target}.{a.name}"
                    if sub in mods:
                        deps.add(sub)
                    elif target in mods:
                        deps.add(target)
        deps.discard(name)
        graph[name] = deps
    return graph


def cycles(graph):
    """The strongly connected components of more than one module (Tarjan's algorithm, iterative)."""
    index, low, stack, on, found, counter = {}, {}, [], set(), [], 0
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on.add(root)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    found.append(sorted(comp))
    return found


def test_the_graph_sees_imports_inside_functions():
    graph = import_graph()
    assert "hlpm_lammps.analysis.run" in graph["hlpm_lammps.runner"]  # module level
    assert "hlpm_lammps.checkpoints" in graph["hlpm_lammps.runner"]  # inside resume_case
    assert "hlpm_lammps.io.groups" in graph["hlpm_lammps.io.thermal_deck"]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycle():
    graph = import_graph()
    found = cycles(graph)
    lines = [" <-> ".join(c) + ": " + "; ".join(f"{m} imports {sorted(graph[m] & set(c))}" for m in c) for c in found]
    assert not found, "import cycles:\n" + "\n".join(lines)


def test_figures_is_a_leaf_of_analysis():
    """analysis/figures.py (saving, layout) imports no other analysis module."""
    graph = import_graph()
    assert not {m for m in graph["hlpm_lammps.analysis.figures"] if m.startswith("hlpm_lammps.analysis")}
