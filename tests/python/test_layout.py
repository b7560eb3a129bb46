"""The package's layout: every module imports on its own in a fresh interpreter, the modules'
import-time imports form no cycle, and the old module names still lead to the new ones."""
import ast
import pathlib
import re
import subprocess
import sys

import pytest

import biobiped

PKG = pathlib.Path(biobiped.__file__).resolve().parent


def module_files():
    """Module name -> source file, for every .py file of the package."""
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = module_files()


def is_package(name):
    return MODULES[name].name == "__init__.py"


def import_edges(name):
    """The package modules that module ``name`` imports when it is imported (its top-level
    import statements; imports inside functions run later and cannot make a cycle). Implicit
    imports of the enclosing packages are left out: Python has them in sys.modules already."""
    tree = ast.parse(MODULES[name].read_text())
    here = name if is_package(name) else name.rsplit(".", 1)[0]
    edges = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            edges.update(a.name for a in node.names if a.name in MODULES)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.rsplit(".", node.level - 1)[0] if node.level > 1 else here
                base = f"{base}.{node.module}" if node.module else base
            else:
                base = node.module or ""
            if base not in MODULES:
                continue
            for a in node.names:
                sub = f"{base}.{a.name}"
                if sub in MODULES:
                    edges.add(sub)
                elif not (name == base or name.startswith(base + ".")):
                    edges.add(base)
    edges.discard(name)
    return edges


def test_no_import_cycle():
    graph = {m: import_edges(m) for m in MODULES}
    state = {}

    def visit(m, path):
        state[m] = "open"
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                raise AssertionError("import cycle: " + " -> ".join(path + [m, n]))
            if n not in state:
                visit(n, path + [m])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [])
    # the old cycle: the command modules imported the command line's package back
    assert "biobiped.cli" not in graph["biobiped.cli.hop"] | graph["biobiped.cli.optimize"]


@pytest.mark.parametrize("name", sorted(n for n in MODULES if "plot" not in n
                                         and n != "biobiped.__main__"))
def test_every_module_imports_alone(name):
    """In a fresh interpreter, importing the module first (before anything else of the
    package) works; matplotlib's modules are tested where matplotlib is installed."""
    subprocess.run([sys.executable, "-c", f"import {name}"], check=True, capture_output=True)


@pytest.mark.parametrize("name", sorted(n for n in MODULES if "plot" in n))
def test_plot_modules_import_alone(name):
    pytest.importorskip("matplotlib")
    subprocess.run([sys.executable, "-c", f"import {name}"], check=True, capture_output=True)


def test_old_names_are_the_new_modules():
    from biobiped import _cli_curves, _cli_design, _cli_hop, cli, design
    from biobiped.cli import curves, hop, optimize
    assert (_cli_curves, _cli_hop, _cli_design) == (curves, hop, optimize)
    assert cli.CLIError is hop.CLIError and callable(cli.main) and cli._out_dir is cli.out_dir
    from biobiped.design import fit, hop_problem, optimizer
    assert design.minimize is optimizer.minimize and design.fit_torque_curve is fit.fit_torque_curve
    assert design.optimize_hop_energy is hop_problem.optimize_hop_energy
    assert design.hop_energy is hop_problem.hop_energy      # the function, not a module
    out = subprocess.run([sys.executable, "-m", "biobiped", "--help"], check=True,
                         capture_output=True, text=True).stdout
    assert "table5" in out and "optimize" in out


def test_help_is_plain_text():
    """--help of every command shows no reStructuredText markup."""
    from biobiped.cli import build_parser
    parser = build_parser()
    texts = [parser.format_help()]
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for p in sub.choices.values():
        texts.append(p.format_help())
        for a in p._actions:
            if a.__class__.__name__ == "_SubParsersAction":
                texts += [q.format_help() for q in a.choices.values()]
    for text in texts:
        assert "``" not in text and ":func:" not in text and ":class:" not in text, text


def test_every_package_is_installed():
    """pyproject.toml lists every package of the tree (a wheel leaves out any it does not)."""
    text = (PKG.parents[1] / "pyproject.toml").read_text()
    listed = set(re.findall(r'"(biobiped[\w.]*)"', text.split("packages =")[1].split("]")[0]))
    assert listed == {n for n in MODULES if is_package(n)}


def test_comments_tell_no_history_and_point_nowhere_outside():
    """Code comments say what is true now (history goes in commit messages and the
    CHANGELOG), and no file points at a file outside the repository."""
    root = pathlib.Path(__file__).resolve().parents[2]
    history = re.compile(r"issue [0-9]+|[0-9]{4}-[0-9]{2}-[0-9]{2}")
    outside = re.compile(r"MODEL\.md|\.\./shared")
    bad = []
    for top in ("csrc", "include", "python", "tests", "docs", "examples", "fuzzing",
                "benchmarks"):
        for p in (root / top).rglob("*"):
            if not p.is_file() or p.suffix not in (".c", ".h", ".py", ".md", ".json", ".in"):
                continue
            text = p.read_text(errors="replace")
            for n, line in enumerate(text.splitlines(), 1):
                if outside.search(line) or (top in ("csrc", "include", "python")
                                            and history.search(line)):
                    bad.append(f"{p.relative_to(root)}:{n}: {line.strip()[:80]}")
    assert not bad, "\n".join(bad)
