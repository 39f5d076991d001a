"""Mutation check of the core modules: does a test fail when one number or sign is wrong?

For each module named in ``tools/mutate.toml`` this makes small mutants of its source, one
change each, and runs the module's own unit tests against every mutant:

- ``const``: a float literal times 1.01 (a 1 % change), an integer literal plus one;
- ``sign``: a unary minus dropped (``-x`` → ``x``), a ``not`` dropped;
- ``swap``: ``+``/``-``, ``*``/``/``, ``<<``/``>>``, ``&``/``|``, ``^``/``|``, ``and``/``or``
  exchanged (in expressions and augmented assignments);
- ``compare``: a comparison negated (``<`` → ``>=``, ``==`` → ``!=``, ``in`` → ``not in``);
- ``drop``: the right-hand term of a sum or difference dropped (``a + b`` → ``a``).

Docstrings, annotations, decorators, ``__all__`` and the arguments of ``raise`` (error
messages) are left alone. A mutant is *killed* when a test fails (or the module no longer
imports), *survives* when all pass, and *times out* past a multiple of the clean run's time.
Mutants listed under ``[[equivalent]]`` in the TOML, each with its reason, cannot change a
result; they are counted apart and left out of the kill rate.

The project's own tool rather than mutmut: mutmut 3 skips decorated functions (every
``@property``, the numba kernels) and module-level code (a CRC table built at import time
shows up as surviving), and it changes a number by adding one rather than by 1 %.

How it runs: this process imports biped and its dependencies once, then forks one child per
mutant; the child forgets the ``biped`` modules, imports the mutated module from its
mutated syntax tree (under the real file name) and runs pytest, fastest test first, stopping
at the first failure. A clean run first records, with a line tracer, which tests run which
lines of the module; a mutant then runs only the tests that reach its lines (all of them for
lines run at import; each test using a module-scoped fixture for lines the fixture runs), and
one that no test reaches survives without a run. The numba kernels are not traced (they run
compiled), so every kernel mutant runs all the tests, with numba's on-disk cache redirected
to a fresh folder.

Each module's outcomes are kept in ``.mutate/``; ``--survivors-only`` reruns just the mutants
the last run of the unchanged module did not kill (tests were added, none taken away).

Usage::

    python tools/mutate.py                      # every module of tools/mutate.toml
    python tools/mutate.py biped.gait.spline    # one or more modules
    python tools/mutate.py --list biped.hw.crc  # the mutants, without running them
    python tools/mutate.py --survivors          # also print each surviving mutant
    python tools/mutate.py --survivors-only     # after adding tests: rerun the survivors
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import copy
import hashlib
import importlib
import importlib.abc
import importlib.machinery
import json
import os
import pkgutil
import signal
import sys
import tempfile
import time
import tomllib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "tools" / "mutate.toml"
RESULTS = ROOT / ".mutate"  # each module's last outcomes, for --survivors-only
PACKAGE = "biped"

_SWAP: dict[type[ast.operator], type[ast.operator]] = {
    ast.Add: ast.Sub,
    ast.Sub: ast.Add,
    ast.Mult: ast.Div,
    ast.Div: ast.Mult,
    ast.LShift: ast.RShift,
    ast.RShift: ast.LShift,
    ast.BitAnd: ast.BitOr,
    ast.BitOr: ast.BitAnd,
    ast.BitXor: ast.BitOr,
}
_NEGATE: dict[type[ast.cmpop], type[ast.cmpop]] = {
    ast.Lt: ast.GtE,
    ast.GtE: ast.Lt,
    ast.Gt: ast.LtE,
    ast.LtE: ast.Gt,
    ast.Eq: ast.NotEq,
    ast.NotEq: ast.Eq,
    ast.Is: ast.IsNot,
    ast.IsNot: ast.Is,
    ast.In: ast.NotIn,
    ast.NotIn: ast.In,
}


# --- mutants -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Mutant:
    """One change to a module's syntax tree.

    Attributes:
        index: Position of the changed node in ``ast.walk`` order of the module.
        kind: ``const``, ``sign``, ``swap``, ``compare`` or ``drop``.
        slot: Which comparison operator of a chained comparison (0 otherwise).
        line: First source line of the changed expression.
        last_line: Its last source line.
        scope: Qualified name of the enclosing function or class ("<module>" at top level).
        before: The changed expression as written.
        after: The expression as the mutant has it.
        key: ``scope: before -> after`` with ``#n`` appended for the n-th repeat (n > 1):
            what ``[[equivalent]]`` entries name, stable when lines move.
    """

    index: int
    kind: str
    slot: int
    line: int
    last_line: int
    scope: str
    before: str
    after: str
    key: str = ""


def _mutated_value(value: object) -> int | float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    if isinstance(value, int):
        return value + 1
    return None if value == 0.0 else value * 1.01


def _skipped_nodes(tree: ast.Module) -> set[int]:
    """ids of nodes never mutated: docstrings, annotations, decorators, __all__, raise."""
    skipped: set[int] = set()

    def skip(node: ast.AST | None) -> None:
        if node is not None:
            skipped.update(id(sub) for sub in ast.walk(node))

    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            for deco in node.decorator_list:
                skip(deco)
            skip(node.returns)
            arguments = node.args
            for arg in [*arguments.posonlyargs, *arguments.args, *arguments.kwonlyargs]:
                skip(arg.annotation)
            skip(arguments.vararg.annotation if arguments.vararg else None)
            skip(arguments.kwarg.annotation if arguments.kwarg else None)
        elif isinstance(node, ast.ClassDef):
            for deco in node.decorator_list:
                skip(deco)
        elif isinstance(node, ast.AnnAssign):
            skip(node.annotation)
        elif (
            isinstance(node, ast.Assign)
            and any(
                isinstance(target, ast.Name) and target.id == "__all__" for target in node.targets
            )
        ) or isinstance(node, ast.Raise | ast.Assert | ast.JoinedStr):
            skip(node)
    return skipped


def _scopes(tree: ast.Module) -> dict[int, str]:
    """Qualified name of the innermost function or class around each node."""
    scope_of: dict[int, str] = {}

    def visit(node: ast.AST, scope: str) -> None:
        for child in ast.iter_child_nodes(node):
            inner = scope
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                inner = child.name if scope == "<module>" else f"{scope}.{child.name}"
            scope_of[id(child)] = inner
            visit(child, inner)

    visit(tree, "<module>")
    return scope_of


def _apply(node: ast.AST, kind: str, slot: int) -> ast.AST:
    """Mutate ``node`` in place or return its replacement."""
    if kind == "const":
        assert isinstance(node, ast.Constant)
        node.value = _mutated_value(node.value)
        return node
    if kind == "sign":
        assert isinstance(node, ast.UnaryOp)
        return node.operand
    if kind == "drop":
        assert isinstance(node, ast.BinOp)
        return node.left
    if kind == "swap":
        if isinstance(node, ast.BoolOp):
            node.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
        else:
            assert isinstance(node, ast.BinOp | ast.AugAssign)
            node.op = _SWAP[type(node.op)]()
        return node
    assert kind == "compare" and isinstance(node, ast.Compare)
    ops = list(node.ops)
    ops[slot] = _NEGATE[type(ops[slot])]()
    node.ops = ops
    return node


def _candidates(node: ast.AST) -> Iterator[tuple[str, int]]:
    if isinstance(node, ast.Constant) and _mutated_value(node.value) is not None:
        yield "const", 0
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.Not):
        yield "sign", 0
    elif isinstance(node, ast.BinOp | ast.AugAssign) and type(node.op) in _SWAP:
        yield "swap", 0
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add | ast.Sub):
            yield "drop", 0
    elif isinstance(node, ast.BoolOp):
        yield "swap", 0
    elif isinstance(node, ast.Compare):
        for slot, op in enumerate(node.ops):
            if type(op) in _NEGATE:
                yield "compare", slot


def _text(node: ast.AST) -> str:
    text = ast.unparse(node)
    return text if len(text) <= 70 else text[:67] + "..."


def mutants_of(source: str) -> list[Mutant]:
    """Every mutant of a module's source, in a stable order."""
    tree = ast.parse(source)
    skipped = _skipped_nodes(tree)
    scope_of = _scopes(tree)
    found: list[Mutant] = []
    seen: dict[str, int] = {}
    parent_of = {id(c): p for p in ast.walk(tree) for c in ast.iter_child_nodes(p)}
    for index, node in enumerate(ast.walk(tree)):
        if id(node) in skipped:
            continue
        for kind, slot in _candidates(node):
            # Name a short change by the expression around it: "out[..., 0, 1]", not "0".
            shown, mutated = node, _apply(copy.deepcopy(node), kind, slot)
            while len(ast.unparse(shown)) < 20 and isinstance(parent_of.get(id(shown)), ast.expr):
                parent = parent_of[id(shown)]
                mutated = _replaced(parent, shown, mutated)
                shown = parent
            before, after = _text(shown), _text(mutated)
            scope = scope_of.get(id(node), "<module>")
            stem = f"{scope}: {before} -> {after}"
            seen[stem] = seen.get(stem, 0) + 1
            key = stem if seen[stem] == 1 else f"{stem} #{seen[stem]}"
            line = getattr(node, "lineno", 0)
            last = getattr(node, "end_lineno", None) or line
            found.append(Mutant(index, kind, slot, line, last, scope, before, after, key))
    return sorted(found, key=lambda m: (m.line, m.index))


def _replaced(parent: ast.AST, child: ast.AST, replacement: ast.AST) -> ast.AST:
    """A copy of ``parent`` with its direct child ``child`` replaced."""
    twin = copy.copy(parent)
    for name, value in ast.iter_fields(parent):
        if value is child:
            setattr(twin, name, replacement)
        elif isinstance(value, list) and any(item is child for item in value):
            setattr(twin, name, [replacement if item is child else item for item in value])
    return twin


def mutated_tree(source: str, mutant: Mutant) -> ast.Module:
    """The module's syntax tree with ``mutant`` applied."""
    tree = ast.parse(source)
    for parent in ast.walk(tree):
        for name, value in ast.iter_fields(parent):
            children = list(enumerate(value)) if isinstance(value, list) else [(-1, value)]
            for position, child in children:
                if not isinstance(child, ast.AST):
                    continue
                child._mutate_parent = (parent, name, position)  # type: ignore[attr-defined]
    target = next(node for i, node in enumerate(ast.walk(tree)) if i == mutant.index)
    owner, name, position = getattr(target, "_mutate_parent", (None, "", -1))
    replacement = _apply(target, mutant.kind, mutant.slot)
    if replacement is not target:
        assert owner is not None
        if position < 0:
            setattr(owner, name, replacement)
        else:
            getattr(owner, name)[position] = replacement
    return ast.fix_missing_locations(tree)


# --- running -------------------------------------------------------------------------------


class _MutantFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports one module from a given syntax tree instead of its file."""

    def __init__(self, name: str, path: Path, tree: ast.Module) -> None:
        self.name, self.path, self.tree = name, path, tree

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname != self.name:
            return None
        return importlib.machinery.ModuleSpec(fullname, self, origin=str(self.path))

    def exec_module(self, module: ModuleType) -> None:
        module.__file__ = str(self.path)
        code = compile(self.tree, str(self.path), "exec")
        exec(code, module.__dict__)


def _warm_up() -> None:
    """Import every biped module (and so numpy, scipy, numba, mujoco ...) in this process."""
    package = importlib.import_module(PACKAGE)
    for info in pkgutil.walk_packages(package.__path__, f"{PACKAGE}."):
        try:
            importlib.import_module(info.name)
        except Exception:
            continue
    import hypothesis  # noqa: F401 - warmed for the children
    import pytest  # noqa: F401


def _child(
    module: str, path: Path, tree: ast.Module | None, tests: list[str], numba_cache: str | None
) -> int:
    os.setpgid(0, 0)
    for name in [n for n in sys.modules if n == PACKAGE or n.startswith(f"{PACKAGE}.")]:
        del sys.modules[name]
    if tree is not None:
        sys.meta_path.insert(0, _MutantFinder(module, path, tree))
    if numba_cache is not None:
        from numba.core import config as numba_config

        numba_config.CACHE_DIR = numba_cache  # type: ignore[attr-defined]
    from hypothesis import settings

    # No example database (a mutant's failure would be replayed on the clean code) and the
    # same examples for every mutant.
    settings.register_profile("mutate", database=None, derandomize=True)
    settings.load_profile("mutate")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    import pytest

    os.chdir(ROOT)
    args = ["-x", "-q", "-p", "no:cacheprovider", "--no-header", "-p", "no:randomly", *tests]
    return int(pytest.main(args))


@dataclass
class _Outcome:
    status: str  # killed, survived, timeout
    seconds: float


def _run_child(
    module: str,
    path: Path,
    tree: ast.Module | None,
    tests: list[str],
    timeout_s: float,
    numba_cache: str | None,
) -> _Outcome:
    start = time.monotonic()
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            code = _child(module, path, tree, tests, numba_cache)
        finally:
            os._exit(code)
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        elapsed = time.monotonic() - start
        if done:
            break
        if elapsed > timeout_s:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            return _Outcome("timeout", elapsed)
        time.sleep(0.02)
    code = os.waitstatus_to_exitcode(status)
    if code in (4, 5) and tree is not None:
        # pytest did not find the named tests: the mutant broke the test module's import, or
        # the test files changed since the clean run. The clean module tells which.
        clean = _run_child(module, path, None, tests, timeout_s, numba_cache)
        if clean.status != "survived":
            raise SystemExit(f"{module}: the tests of the clean run are gone (exit {code})")
    return _Outcome("survived" if code == 0 else "killed", elapsed)


_CLEAN_RUN_PLUGIN = '''
"""Clean run of tools/mutate.py: each test's time and the target's lines it runs."""
import json, os, sys, threading
import pytest

TARGET = os.environ["MUTATE_TARGET"]
_now = ["<import>"]
_lines = {}
_durations = {}
_fixtures = {}


def _local(frame, event, arg):
    if event == "line":
        _lines.setdefault(_now[0], set()).add(frame.f_lineno)
    return _local


def _global(frame, event, arg):
    if frame.f_code.co_filename != TARGET:
        return None
    _lines.setdefault(_now[0], set()).add(frame.f_lineno)
    return _local


def pytest_configure(config):
    sys.settrace(_global)
    threading.settrace(_global)


def pytest_collection_modifyitems(items):
    for item in items:
        _fixtures[item.nodeid] = list(getattr(item, "fixturenames", ()))


def pytest_runtest_logstart(nodeid, location):
    _now[0] = nodeid


@pytest.hookimpl(hookwrapper=True)
def pytest_fixture_setup(fixturedef, request):
    # A module or session fixture runs once, in whichever test needs it first: its lines
    # belong to every test that uses it.
    before = _now[0]
    if fixturedef.scope != "function":
        _now[0] = "fixture:" + fixturedef.argname
    yield
    _now[0] = before


def pytest_runtest_logreport(report):
    _durations[report.nodeid] = _durations.get(report.nodeid, 0.0) + report.duration


def pytest_sessionfinish(session):
    sys.settrace(None)
    threading.settrace(None)
    with open(os.environ["MUTATE_CLEAN_RUN"], "w") as f:
        json.dump({"durations": _durations, "fixtures": _fixtures,
                   "lines": {k: sorted(v) for k, v in _lines.items()}}, f)
'''


@dataclass(frozen=True)
class CleanRun:
    """What one clean run of a module's tests found.

    Attributes:
        tests: Test ids, fastest first.
        seconds: Time of the clean run (traced) in [s].
        lines_by_test: Target lines each test ran; "<import>" holds those run at import.
        traced: False where the target runs compiled (numba): then every test counts.
    """

    tests: list[str]
    seconds: float
    lines_by_test: dict[str, set[int]]
    traced: bool

    def tests_for(self, first_line: int, last_line: int) -> list[str] | None:
        """Tests that ran any of the lines (fastest first); None when no run reached them."""
        if not self.traced:
            return self.tests
        lines = set(range(first_line, last_line + 1))
        if lines & self.lines_by_test.get("<import>", set()):
            return self.tests
        chosen = {test for test, ran in self.lines_by_test.items() if ran & lines}
        if not chosen:
            return None
        return [test for test in self.tests if test in chosen]


def _clean_run(module: str, path: Path, files: list[str], traced: bool) -> CleanRun:
    """Run the tests of ``files`` on the clean module once, tracing the lines they run."""
    with tempfile.TemporaryDirectory() as folder:
        plugin = Path(folder) / "mutate_clean_run.py"
        plugin.write_text(_CLEAN_RUN_PLUGIN)
        out = Path(folder) / "clean_run.json"
        os.environ["MUTATE_CLEAN_RUN"] = str(out)
        os.environ["MUTATE_TARGET"] = str(path) if traced else "<none>"
        sys.path.insert(0, folder)
        try:
            clean = _run_child(module, path, None, ["-p", "mutate_clean_run", *files], 900, None)
        finally:
            sys.path.remove(folder)
        if clean.status != "survived":
            raise SystemExit(f"{module}: the clean tests fail ({' '.join(files)}); fix them first")
        found = json.loads(out.read_text())
    durations: dict[str, float] = found["durations"]
    fixtures: dict[str, list[str]] = found["fixtures"]
    lines_by_test: dict[str, set[int]] = {}
    for key, lines in found["lines"].items():
        if key.startswith("fixture:"):
            users = [t for t, names in fixtures.items() if key[len("fixture:") :] in names]
        else:
            users = [key]
        for user in users:
            lines_by_test.setdefault(user, set()).update(lines)
    tests = sorted(durations, key=durations.__getitem__)
    return CleanRun(tests, clean.seconds, lines_by_test, traced)


_DETECTED = ("killed", "timeout")


@dataclass
class Tally:
    """Counts of one module's run."""

    module: str
    mutants: int = 0
    killed: int = 0
    survived: int = 0
    timeout: int = 0
    equivalent: int = 0
    skipped: int = 0
    seconds: float = 0.0
    survivors: list[Mutant] = field(default_factory=list)

    @property
    def kill_rate(self) -> float:
        """Killed or timed out, over the mutants run that are not equivalent."""
        tried = self.killed + self.survived + self.timeout
        return (self.killed + self.timeout) / tried if tried else float("nan")


def module_path(module: str) -> Path:
    """The source file of a biped module (without importing it)."""
    spec = importlib.util.find_spec(module)
    if spec is None or spec.origin is None:
        raise SystemExit(f"no module {module}")
    return Path(spec.origin)


def run_module(
    module: str,
    files: list[str],
    equivalent: dict[str, str],
    max_seconds: float,
    progress: bool,
    confirm: bool = False,
    survivors_only: bool = False,
) -> Tally:
    """Run every mutant of ``module`` against ``files``; stop starting new ones after max.

    With ``survivors_only``, a mutant that the last run (of this same source) killed counts
    as killed without running again: tests were added, none taken away.
    """
    path = module_path(module)
    source = path.read_text()
    mutants = mutants_of(source)
    tally = Tally(module, mutants=len(mutants))
    stale = sorted(set(equivalent) - {m.key for m in mutants})
    for key in stale:
        print(f"   warning: [[equivalent]] names no mutant of {module}: {key}", flush=True)
    digest = hashlib.sha256(source.encode()).hexdigest()
    record = RESULTS / f"{module}.json"
    before: dict[str, str] = {}
    if survivors_only and record.exists():
        saved = json.loads(record.read_text())
        if saved.get("source_sha256") == digest:
            before = saved["outcomes"]
    outcomes: dict[str, str] = {}
    compiled = "numba" in source
    to_run = [m for m in mutants if m.key not in equivalent and before.get(m.key) not in _DETECTED]
    # The clean run (which also checks that the tests pass) only when a mutant needs it.
    clean = _clean_run(module, path, files, traced=not compiled) if to_run else None
    timeout_s = 3.0 * clean.seconds + 10.0 if clean else 0.0
    start = time.monotonic()
    with tempfile.TemporaryDirectory() as cache_root:
        for number, mutant in enumerate(mutants):
            if mutant.key in equivalent:
                tally.equivalent += 1
                continue
            if before.get(mutant.key) in _DETECTED:
                status = before[mutant.key]
                setattr(tally, status, getattr(tally, status) + 1)
                outcomes[mutant.key] = status
                continue
            if time.monotonic() - start > max_seconds:
                tally.skipped += 1
                continue
            assert clean is not None
            tests = clean.tests_for(mutant.line, mutant.last_line)
            tree = mutated_tree(source, mutant)
            if tests is None:
                outcome = _Outcome("survived", 0.0)  # no test runs this line
            else:
                cache = tempfile.mkdtemp(dir=cache_root) if compiled else None
                outcome = _run_child(module, path, tree, tests, timeout_s, cache)
                if confirm and outcome.status == "survived" and len(tests) < len(clean.tests):
                    # A test outside the chosen ones may still see it (state kept between
                    # tests): confirm on all of them.
                    outcome = _run_child(module, path, tree, clean.tests, timeout_s, cache)
            setattr(tally, outcome.status, getattr(tally, outcome.status) + 1)
            outcomes[mutant.key] = outcome.status
            if outcome.status == "survived":
                tally.survivors.append(mutant)
            if progress:
                ran = "not run: no test reaches it" if tests is None else f"{len(tests)} tests"
                print(
                    f"  {number + 1}/{len(mutants)} {outcome.status:8} {outcome.seconds:5.1f} s"
                    f" {ran:>9}  line {mutant.line}: {mutant.key}",
                    flush=True,
                )
    tally.seconds = time.monotonic() - start
    RESULTS.mkdir(exist_ok=True)
    record.write_text(json.dumps({"source_sha256": digest, "outcomes": outcomes}, indent=1))
    return tally


def table(tallies: list[Tally]) -> str:
    """The per-module table, in Markdown."""
    rows = [
        "| module | mutants | killed | survived | timeout | equivalent | not run | kill rate |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for t in tallies:
        rows.append(
            f"| `{t.module}` | {t.mutants} | {t.killed} | {t.survived} | {t.timeout} "
            f"| {t.equivalent} | {t.skipped} | {100 * t.kill_rate:.1f} % |"
        )
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    """Command line: see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("modules", nargs="*", help="biped modules (default: all configured)")
    parser.add_argument("--list", action="store_true", help="print the mutants, run nothing")
    parser.add_argument("--survivors", action="store_true", help="print each survivor")
    parser.add_argument("--progress", action="store_true", help="print each mutant's outcome")
    parser.add_argument(
        "--survivors-only",
        action="store_true",
        help="rerun only the mutants the last run of an unchanged module did not kill",
    )
    parser.add_argument(
        "--confirm", action="store_true", help="rerun each survivor on all the module's tests"
    )
    parser.add_argument(
        "--max-seconds", type=float, default=900.0, help="time cap per module [s] (default 900)"
    )
    options = parser.parse_args(argv)
    config = tomllib.loads(CONFIG.read_text())
    mapping: dict[str, list[str]] = config["modules"]
    equivalent: dict[str, dict[str, str]] = {}
    for entry in config.get("equivalent", []):
        equivalent.setdefault(entry["module"], {})[entry["mutant"]] = entry["reason"]
    modules = options.modules or list(mapping)
    unknown = [m for m in modules if m not in mapping]
    if unknown:
        parser.error(f"not in {CONFIG.name}: {', '.join(unknown)}")
    if options.list:
        for module in modules:
            for mutant in mutants_of(module_path(module).read_text()):
                mark = "  (equivalent)" if mutant.key in equivalent.get(module, {}) else ""
                print(f"{module}:{mutant.line} {mutant.kind:7} {mutant.key}{mark}")
        return 0
    os.environ.setdefault("MPLBACKEND", "Agg")
    _warm_up()
    tallies = []
    for module in modules:
        print(f"== {module} against {' '.join(mapping[module])}", flush=True)
        tally = run_module(
            module,
            mapping[module],
            equivalent.get(module, {}),
            options.max_seconds,
            options.progress,
            options.confirm,
            options.survivors_only,
        )
        print(
            f"   {tally.mutants} mutants, {tally.survived} survived, {tally.seconds:.0f} s",
            flush=True,
        )
        if options.survivors:
            for mutant in tally.survivors:
                print(f"   survived  line {mutant.line}: {mutant.key}")
        tallies.append(tally)
    print()
    print(table(tallies))
    return 0 if all(t.survived == 0 for t in tallies) else 1


if __name__ == "__main__":
    sys.exit(main())
