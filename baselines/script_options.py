"""One schema for the training scripts' options, on the command line and in config files alike.

Every option's argparse ``type`` is one of the checkers below (`Int`, `Float`, `PathValue`),
or the option has argparse ``choices``, or it is a flag. argparse applies the checker to the
command line's text; `parse_with_config` applies the same checker (or the same choices) to the
config file's TOML values, which argparse never sees. So a value is refused the same way
wherever it comes from, before any work, with one line naming the option and exit status 2
(``parser.error``).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import tomllib

# The engine's bounds (docs/reliability.md): threads of a batch, worlds of a batch, slots.
MAX_THREADS = 1024
MAX_WORLDS = 2**16
MAX_SEED = 2**32 - 1  # SB3 seeds numpy's legacy generator, which takes 32 bits


class Int:
    """An integer in ``[low, high]`` (``None``: unbounded); a bool or a float is refused."""

    def __init__(self, low: int | None = None, high: int | None = None) -> None:
        self.low, self.high = low, high
        self.__name__ = "integer"  # argparse's name for the type in its messages

    def __call__(self, text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        return self.check(value)

    def check(self, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise argparse.ArgumentTypeError(f"expected an integer, got {value!r}")
        if self.low is not None and value < self.low:
            raise argparse.ArgumentTypeError(f"must be >= {self.low}, got {value}")
        if self.high is not None and value > self.high:
            raise argparse.ArgumentTypeError(f"must be <= {self.high}, got {value}")
        return value


class Float:
    """A finite number in ``[low, high]`` (``None``: unbounded; ``open_low``: ``> low``)."""

    def __init__(self, low: float | None = None, high: float | None = None, *, open_low: bool = False) -> None:
        self.low, self.high, self.open_low = low, high, open_low
        self.__name__ = "number"

    def __call__(self, text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        return self.check(value)

    def check(self, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise argparse.ArgumentTypeError(f"expected a number, got {value!r}")
        try:
            number = float(value)
        except OverflowError:  # an int beyond float's range
            number = math.inf
        if not math.isfinite(number):
            raise argparse.ArgumentTypeError(f"must be finite, got {value!r}")
        if self.low is not None and (number <= self.low if self.open_low else number < self.low):
            raise argparse.ArgumentTypeError(f"must be {'>' if self.open_low else '>='} {self.low}, got {value!r}")
        if self.high is not None and number > self.high:
            raise argparse.ArgumentTypeError(f"must be <= {self.high}, got {value!r}")
        return number


class PathValue:
    """A file or folder path (a string in a config file)."""

    __name__ = "path"

    def __call__(self, text: str) -> Path:
        return self.check(text)

    def check(self, value: Any) -> Path:
        if not isinstance(value, str) or not value or "\0" in value:
            raise argparse.ArgumentTypeError(f"expected a path, got {value!r}")
        return Path(value)


def has_checker(action: argparse.Action) -> bool:
    """Whether the option's type is one of the checkers above (by its ``check``: a script and
    its tests may hold two copies of this module)."""
    return callable(getattr(action.type, "check", None))


FLAG_ACTIONS = (argparse._StoreTrueAction, argparse._StoreFalseAction, argparse.BooleanOptionalAction)


def check_value(action: argparse.Action, value: Any) -> Any:
    """``value`` as option ``action`` takes it, by the parser's own schema (its checker, its
    choices, a flag's bool, else a string); raises ``argparse.ArgumentTypeError``."""
    if isinstance(action, FLAG_ACTIONS):
        if not isinstance(value, bool):
            raise argparse.ArgumentTypeError(f"expected true or false, got {value!r}")
        return value
    if not isinstance(action, argparse._StoreAction) or action.nargs is not None:
        raise argparse.ArgumentTypeError("cannot be set in a config file")
    if has_checker(action):
        value = action.type.check(value)
    elif action.type is not None or not isinstance(value, str):
        raise argparse.ArgumentTypeError(f"expected a string, got {value!r}")
    if action.choices is not None and value not in action.choices:
        raise argparse.ArgumentTypeError(f"expected one of {sorted(action.choices)}, got {value!r}")
    return value


def unchecked_options(parser: argparse.ArgumentParser) -> list[str]:
    """Options of ``parser`` that take a value but have neither a checker nor choices (free text:
    a scenario name, a list of names); the script checks them itself."""
    return [
        a.dest for a in parser._actions
        if isinstance(a, argparse._StoreAction) and a.choices is None and not has_checker(a)
    ]  # fmt: skip


def read_config(parser: argparse.ArgumentParser, path: Path) -> dict[str, Any]:
    """``path``'s TOML table; an unreadable or malformed file is ``parser.error``."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as error:
        parser.error(f"--config: cannot read {path}: {error.strerror or error}")
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        parser.error(f"--config: {path}: not TOML: {error}")


def parse_with_config(
    parser: argparse.ArgumentParser, argv: list[str] | None, command_line_only: tuple[str, ...] = ("resume",)
) -> argparse.Namespace:
    """The command line over ``--config``'s file (options with underscores, plus ``parts``) over
    the parser's defaults. Every value of the file goes through `check_value`; an option the
    parser does not know, one of ``command_line_only`` or a bad value is ``parser.error`` naming
    the file and the option. ``args.parts``: the file's ``parts`` (not checked here), or None."""
    known, _ = parser.parse_known_args(argv)
    parts = None
    if getattr(known, "config", None) is not None:
        config = read_config(parser, known.config)
        parts = config.pop("parts", None)
        actions = {a.dest: a for a in parser._actions if a.dest not in ("help", "config", *command_line_only)}
        unknown = sorted(set(config) - set(actions))
        if unknown:
            parser.error(f"{known.config}: unknown option(s) {unknown}; options: {sorted(actions)}")
        values = {}
        for name, value in config.items():
            try:
                values[name] = check_value(actions[name], value)
            except argparse.ArgumentTypeError as error:
                parser.error(f"{known.config}: {name}: {error}")
        parser.set_defaults(**values)
    args = parser.parse_args(argv)
    args.parts = parts
    return args


PART_KEYS = ("scenario", "generate", "num_worlds", "layout")
PART_LAYOUTS = ("fixed", "per_world")
PART_WORLDS = Int(1, MAX_WORLDS)
# A per-world part is a batch per world, each with its own map and fixed costs (about 1 MiB).
PER_WORLD_MAPS = Int(1, 256)


def check_parts(parts: Any) -> list[dict[str, Any]] | None:
    """The config file's ``parts`` (the training distribution) in form: a list of tables, each
    with ``num_worlds`` and exactly one of ``scenario`` (a name or path) or ``generate`` (the
    generator's arguments, a table). Raises ``ValueError`` naming the part and the key; what the
    scenarios mean is for the engine to check."""
    if parts is None:
        return None
    if not isinstance(parts, list) or not parts:
        raise ValueError(f"parts: expected a non-empty list of tables ([[parts]]), got {parts!r:.80}")
    for i, part in enumerate(parts):
        if not isinstance(part, dict):
            raise ValueError(f"parts[{i}]: expected a table, got {part!r:.80}")
        unknown = sorted(set(part) - set(PART_KEYS))
        if unknown:
            raise ValueError(f"parts[{i}]: unknown key(s) {unknown}; keys: {list(PART_KEYS)}")
        if "scenario" in part and (not isinstance(part["scenario"], str) or not part["scenario"]):
            raise ValueError(
                f"parts[{i}].scenario: expected a built-in name or a TOML path, got {part['scenario']!r:.80}"
            )
        if "generate" in part and not isinstance(part["generate"], dict):
            raise ValueError(
                f"parts[{i}].generate: expected a table of generator arguments, got {part['generate']!r:.80}"
            )
        if ("scenario" in part) == ("generate" in part):
            raise ValueError(f"parts[{i}]: give exactly one of 'scenario' or 'generate'")
        if part.get("layout", "fixed") not in PART_LAYOUTS:
            raise ValueError(f"parts[{i}].layout: expected one of {list(PART_LAYOUTS)}, got {part['layout']!r:.80}")
        per_world = part.get("layout") == "per_world"
        if per_world and "generate" not in part:
            raise ValueError(f"parts[{i}].layout: \"per_world\" needs a 'generate' table (a map per world)")
        if "num_worlds" not in part:
            raise ValueError(f"parts[{i}].num_worlds: missing (the part's worlds per batch step)")
        try:
            (PER_WORLD_MAPS if per_world else PART_WORLDS).check(part["num_worlds"])
        except argparse.ArgumentTypeError as error:
            raise ValueError(f"parts[{i}].num_worlds{' (a map per world)' if per_world else ''}: {error}") from None
    return parts


def main(argv: list[str] | None = None) -> None:
    """Check a config file against a script's schema without running anything."""
    parser = argparse.ArgumentParser(
        description="Check a training config file (and the scenarios it names) as the script would, "
        "without running anything: exit status 0 and 'ok', or one line naming the bad value and 2."
    )
    parser.add_argument("script", choices=("ppo", "imitate"), help="the script whose options the file sets")
    parser.add_argument("config", help="the TOML file")
    args = parser.parse_args(argv)
    import importlib

    importlib.import_module(f"baselines.{args.script}").parse_args(["--config", args.config])
    print(f"{args.config}: ok")


if __name__ == "__main__":
    main()
