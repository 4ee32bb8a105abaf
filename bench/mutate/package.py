"""The reference controller's sources loaded as a fresh pure-Python package, one file mutated.

The installed controller is compiled with mypyc (:mod:`bench._compiled`), so it cannot be
patched in place. A :class:`MutantPackage` execs every ``bench/controller`` source as a package
of its own, ``bench_mutant_<n>``, with the imports of ``bench.controller.X`` rewritten to it:
the mutant's modules call each other and nothing else of the bench changes. Mutant 0 is the
unmutated reference loaded the same way (the control run).
"""

from __future__ import annotations

import ast
import importlib.abc
import importlib.machinery
import importlib.util
import linecache
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

from bench.mutate.model import Mutant
from bench.mutate.python_ops import apply

PACKAGE = "bench.controller"
#: controller files that are not the firmware's specification (or not code)
EXCLUDED = frozenset({"__init__.py", "faulty.py"})
PREFIX = "bench_mutant_"


def controller_dir() -> Path:
    """The directory of the reference controller's sources."""
    import bench.controller

    return Path(bench.controller.__file__).resolve().parent


def controller_files(root: Path | None = None) -> list[Path]:
    """Every controller source that mutants are made of (all but ``EXCLUDED``), sorted."""
    d = root or controller_dir()
    return sorted(p for p in d.glob("*.py") if p.name not in EXCLUDED)


def read_sources(root: Path | None = None) -> dict[str, str]:
    """File name -> source of the controller package (``__init__.py`` included)."""
    d = root or controller_dir()
    out = {p.name: p.read_text(encoding="utf-8") for p in controller_files(d)}
    init = d / "__init__.py"
    out["__init__.py"] = init.read_text(encoding="utf-8") if init.is_file() else ""
    return out


class _Rewriter(ast.NodeTransformer):
    """``bench.controller[.X]`` imports -> ``<package>[.X]`` for the modules of the package."""

    def __init__(self, package: str, modules: set[str]) -> None:
        self.package = package
        self.modules = modules

    def _map(self, name: str | None) -> str | None:
        if name == PACKAGE:
            return self.package
        if name and name.startswith(PACKAGE + "."):
            sub = name[len(PACKAGE) + 1 :]
            if sub.split(".")[0] in self.modules:
                return f"{self.package}.{sub}"
        return None

    def visit_ImportFrom(self, node: ast.ImportFrom) -> ast.ImportFrom:
        new = self._map(node.module) if node.level == 0 else None
        if new is not None:
            node.module = new
        return node

    def visit_Import(self, node: ast.Import) -> ast.Import:
        for alias in node.names:
            new = self._map(alias.name)
            if new is not None and alias.asname is not None:  # a bare import keeps its name
                alias.name = new
        return node


class _Loader(importlib.abc.Loader):
    def __init__(self, pkg: MutantPackage) -> None:
        self.pkg = pkg

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return None

    def exec_module(self, module: ModuleType) -> None:
        name = module.__name__
        file = "__init__.py" if name == self.pkg.name else name.rsplit(".", 1)[1] + ".py"
        code = self.pkg.code(file)
        exec(code, module.__dict__)


class _Finder(importlib.abc.MetaPathFinder):
    def __init__(self, pkg: MutantPackage) -> None:
        self.pkg = pkg

    def find_spec(
        self, fullname: str, path: Sequence[str] | None = None, target: Any = None
    ) -> importlib.machinery.ModuleSpec | None:
        pkg = self.pkg
        if fullname == pkg.name:
            spec = importlib.machinery.ModuleSpec(fullname, _Loader(pkg), is_package=True)
            spec.origin = pkg.filename("__init__.py")
            spec.has_location = True  # __file__: tracebacks and the tracer see it
            spec.submodule_search_locations = []
            return spec
        head, _, tail = fullname.rpartition(".")
        if head == pkg.name and f"{tail}.py" in pkg.sources:
            spec = importlib.machinery.ModuleSpec(fullname, _Loader(pkg))
            spec.origin = pkg.filename(f"{tail}.py")
            spec.has_location = True
            return spec
        return None


class MutantPackage:
    """The controller sources as the package ``bench_mutant_<index>``, with ``mutant`` applied
    (None: the unmutated control)."""

    def __init__(
        self,
        index: int,
        mutant: Mutant | None = None,
        sources: dict[str, str] | None = None,
    ) -> None:
        self.index = index
        self.name = f"{PREFIX}{index}"
        self.mutant = mutant
        self.sources = dict(sources if sources is not None else read_sources())
        if mutant is not None:
            if mutant.file not in self.sources:
                raise KeyError(f"mutant {mutant.id}: no controller file {mutant.file}")
            self.sources[mutant.file] = apply(self.sources[mutant.file], mutant)
        self._finder: _Finder | None = None

    def filename(self, file: str) -> str:
        """The name tracebacks and the coverage tracer see for one of its files."""
        return f"<{self.name}>/{file}"

    def code(self, file: str) -> Any:
        source = self.sources[file]
        tree = ast.parse(source, filename=self.filename(file))
        modules = {f[:-3] for f in self.sources if f != "__init__.py"}
        tree = ast.fix_missing_locations(_Rewriter(self.name, modules).visit(tree))
        fname = self.filename(file)
        linecache.cache[fname] = (len(source), None, source.splitlines(True), fname)
        return compile(tree, fname, "exec", dont_inherit=True)

    def load(self) -> ModuleType:
        """Import every module of the package (import-time failures surface here)."""
        if self._finder is None:
            # an earlier package of the same number in this process gives way
            for f in [f for f in sys.meta_path if isinstance(f, _Finder)]:
                if f.pkg.name == self.name:
                    f.pkg.unload()
            self._drop_modules()
            self._finder = _Finder(self)
            sys.meta_path.insert(0, self._finder)
        top = importlib.import_module(self.name)
        for file in sorted(self.sources):
            if file != "__init__.py":
                importlib.import_module(f"{self.name}.{file[:-3]}")
        return top

    def module(self, file: str) -> ModuleType:
        """One module by file name ("reference.py") or module name ("reference")."""
        stem = file[:-3] if file.endswith(".py") else file
        return importlib.import_module(f"{self.name}.{stem}")

    def find(self, attr: str) -> Any:
        """The object ``attr`` defined in one of the package's modules (``ReferenceController``
        wherever the controller's split put it)."""
        self.load()
        for file in sorted(self.sources):
            if file == "__init__.py":
                continue
            mod = self.module(file)
            obj = getattr(mod, attr, None)
            if obj is not None and getattr(obj, "__module__", None) == mod.__name__:
                return obj
        raise AttributeError(f"no module of the controller package defines {attr}")

    def unload(self) -> None:
        """Remove the package from ``sys.modules`` and the import system."""
        if self._finder is not None and self._finder in sys.meta_path:
            sys.meta_path.remove(self._finder)
        self._finder = None
        self._drop_modules()

    def _drop_modules(self) -> None:
        for name in [n for n in sys.modules if n == self.name or n.startswith(self.name + ".")]:
            del sys.modules[name]
