"""What the project's scripts share on the command line: the help formatter, and `needs_extra`
(``--help`` without a script's optional packages; one line naming the extra otherwise)."""

from __future__ import annotations

import argparse
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types
from pathlib import Path
from typing import Any


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` keeps the script's docstring as written and shows every option's default."""


def _asks_for_help(argv: list[str]) -> bool:
    return any(arg in ("-h", "--help") for arg in argv)


class _StandinMeta(type):
    """The class of `_Standin` classes: any attribute of one is another (``torch.nn.Module``)."""

    def __getattr__(cls, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return _StandinMeta(name, (_Standin,), {})

    def __getitem__(cls, item: Any) -> Any:
        return cls


class _Standin(metaclass=_StandinMeta):
    """What a missing module's names are while ``--help`` prints: classes to subclass, callables,
    decorators (``@torch.no_grad()``); nothing runs them."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return args[0] if len(args) == 1 and callable(args[0]) and not kwargs else self

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return _Standin()


class _StandinModule(types.ModuleType):
    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return _StandinMeta(name, (_Standin,), {})


class _StandinFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports of ``packages`` (and their submodules) give stand-in modules."""

    def __init__(self, packages: list[str]) -> None:
        self.packages = set(packages)

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        if fullname.split(".")[0] not in self.packages:
            return None
        return importlib.machinery.ModuleSpec(fullname, self, is_package=True)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        module = _StandinModule(spec.name)
        module.__path__ = []
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        pass


def _installed(package: str) -> bool:
    try:
        return importlib.util.find_spec(package) is not None
    except (ImportError, ValueError):  # a finder refused it, or a broken half-import
        return False


def needs_extra(extra: str, *packages: str) -> None:
    """Called by a script before it imports ``packages``, which the ``extra`` of the package
    installs: when one is missing, ``--help`` still prints (the missing packages' names are
    stand-ins while the script's module runs up to argparse, which exits), and anything else
    exits at once with one line naming the extra (``pip install uav_info_env[train]``)."""
    missing = [p for p in packages if not _installed(p)]
    if not missing:
        return
    if _asks_for_help(sys.argv[1:]):
        sys.meta_path.insert(0, _StandinFinder(missing))
        return
    script = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else "this script"
    raise SystemExit(f"{script} needs {', '.join(missing)}, not installed here: pip install uav_info_env[{extra}]")


def progress(iterable: Any, *, total: int | None = None, desc: str | None = None, unit: str = "it") -> Any:
    """``iterable`` with a progress bar on stderr: tqdm's (the ``train`` and ``stats`` extras
    bring it), or without tqdm a one-line counter. `say` prints beside it."""
    try:
        from tqdm import tqdm
    except ImportError:
        return _counter(iterable, total, desc)
    return tqdm(iterable, total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True)


def _counter(iterable: Any, total: int | None, desc: str | None) -> Any:
    if total is None and hasattr(iterable, "__len__"):
        total = len(iterable)
    label = f"{desc}: " if desc else ""
    n = 0
    for n, item in enumerate(iterable, 1):
        yield item
        sys.stderr.write(f"\r{label}{n}/{total if total is not None else '?'}")
        sys.stderr.flush()
    if n:
        sys.stderr.write("\n")


def say(text: str) -> None:
    """Prints ``text`` on stdout without breaking a `progress` bar (tqdm's ``write``)."""
    try:
        from tqdm import tqdm
    except ImportError:
        print(text, flush=True)
        return
    tqdm.write(text, file=sys.stdout)
