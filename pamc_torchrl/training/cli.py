"""The recipes' Hydra entry point: config mistakes end in one line that names the override.

Hydra alone answers ``episodes=abc`` with a few frames of traceback and a pointer to
``HYDRA_FULL_ERROR=1``, and an unknown key ``foo=1`` with a message about "struct". A recipe
decorated with :func:`hydra_recipe` checks the command line first (compose the config, then
validate it with the recipe's schema) and prints, for example::

    evaluate.py: error: episodes=abc (override 'episodes=abc'): Value 'abc' of type 'str' could not be converted to Integer

to stderr, exiting with status 2 (as ``argparse`` does). Errors about user input raised while
the recipe runs (:class:`~pamc_torchrl.validation.InputError`, e.g. a missing checkpoint) are
printed the same way; anything else is a bug and keeps its traceback. ``HYDRA_FULL_ERROR=1``
shows the traceback of every error.

Examples:
    A recipe (``recipes/evaluate.py``)::

        @hydra_recipe("evaluate", schema=evaluate_config)
        def main(cfg: EvaluateConfig) -> None:
            evaluate(cfg)

        if __name__ == "__main__":
            main()
"""

from __future__ import annotations

import functools
import inspect
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from pamc_torchrl.validation import InputError

__all__ = ["hydra_recipe", "RecipeConfigError", "check_overrides"]

_HYDRA_FLAGS = ("-h", "--help", "--hydra-help", "--version", "--cfg", "-c", "--resolve", "--package", "-p",
                "--info", "-i", "--shell-completion", "-sc", "--config-path", "-cp", "--config-name", "-cn",
                "--config-dir", "-cd", "--experimental-rerun")
"""Hydra's own flags: with one of them the command line is Hydra's to read, not checked here."""
_MULTIRUN_FLAGS = ("-m", "--multirun")


class RecipeConfigError(InputError, ValueError):
    """A recipe's configuration (its yaml plus the command-line overrides) is not valid."""


def _override_for(key: str | None, overrides: Sequence[str]) -> str | None:
    """The command-line override that set ``key`` (exact, or ending in ``.key``), if any."""
    if not key:
        return None
    for text in reversed(overrides):
        name = text.split("=", 1)[0].lstrip("+~")
        if name == key or name.endswith("." + key) or key.endswith("." + name):
            return text
    return None


def _one_line(text: str) -> str:
    return " ".join(part.strip() for part in str(text).strip().splitlines()[:1])


def _describe(error: BaseException, overrides: Sequence[str]) -> str:
    """One line for a config error: the field, the value, what is allowed, and the override."""
    from omegaconf.errors import ConfigKeyError, OmegaConfBaseException

    if isinstance(error, ConfigKeyError) or (isinstance(error, OmegaConfBaseException)
                                             and "not in struct" in str(error)):
        key = getattr(error, "full_key", None) or ""
        override = _override_for(key, overrides)
        return f"{key} is not a setting of this recipe" + (f" (override {override!r})" if override else "")
    if isinstance(error, OmegaConfBaseException):
        key = getattr(error, "full_key", None) or getattr(error, "key", None)
        value = getattr(error, "value", None)
        override = _override_for(str(key) if key else None, overrides)
        where = f"{key}={value!r}" if key else ""
        return f"{where}{' ' if where else ''}(override {override!r}): {_one_line(error.msg)}" if override \
            else f"{where}: {_one_line(error.msg)}"
    message = _one_line(error)
    name = message.split("=", 1)[0] if "=" in message.split(" ", 1)[0] else None
    override = _override_for(name, overrides)
    return message + (f" (override {override!r})" if override else "")


def _settings_of(config_dir: Path, config_name: str, key: str) -> str:
    """``"(settings of recipes/conf/x.yaml[: group]: a, b, c)"`` for the group that holds ``key``."""
    from omegaconf import DictConfig, OmegaConf

    path = config_dir / f"{config_name}.yaml"
    try:
        node: Any = OmegaConf.load(path)
    except Exception:  # noqa: BLE001  (the list is a courtesy; composing already failed)
        return f"see {path}"
    group = key.rsplit(".", 1)[0] if "." in key else ""
    for part in filter(None, group.split(".")):
        node = node.get(part) if isinstance(node, DictConfig) else None
    if not isinstance(node, DictConfig):
        return f"see {path}"
    names = [k for k in node.keys() if k != "hydra"]
    return f"settings{' of ' + group if group else ''} in {config_dir.name}/{path.name}: {', '.join(map(str, names))}"


def _composition_message(error: BaseException, overrides: Sequence[str], config_dir: Path, config_name: str) -> str:
    """One line for a failure to compose the config (unknown key, unparsable override)."""
    cause = error.__cause__ or error.__context__
    text = str(error)
    if "Could not override" in text or "not in struct" in text or (cause is not None and "not in struct" in str(cause)):
        key = text.split("'", 2)[1] if text.startswith("Could not override '") else getattr(cause, "full_key", "")
        override = _override_for(key, overrides) or key
        return (f"{key} is not a setting of this recipe (override {override!r}); "
                f"{_settings_of(config_dir, config_name, key)}")
    override = getattr(error, "override", None)
    if override is not None:  # hydra's OverrideParseException
        return f"cannot parse the override {override!r}: {_one_line(text)} (write key=value, e.g. episodes=2)"
    return _one_line(text)


def check_overrides(config_dir: str | os.PathLike, config_name: str, overrides: Sequence[str],
                    schema: Callable[[Any], Any] | None = None) -> Any:
    """Composes ``config_name`` with ``overrides`` and validates it with ``schema``.

    Args:
        config_dir: folder of the recipe's yaml files.
        config_name: the yaml's name without ``.yaml``.
        overrides: Hydra overrides (``["episodes=2", "seed=1"]``).
        schema: the recipe's ``DictConfig -> settings`` function (``None``: composition only).

    Returns:
        The validated settings (or the composed ``DictConfig`` without a schema).

    Raises:
        RecipeConfigError: one line naming the override and what is allowed.
    """
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    if GlobalHydra.instance().is_initialized():
        GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(Path(config_dir).resolve()), version_base="1.3"):
            cfg = compose(config_name, overrides=list(overrides))
    except (HydraException, OmegaConfBaseException) as error:
        raise RecipeConfigError(_composition_message(error, overrides, Path(config_dir), config_name)) from error
    finally:
        if GlobalHydra.instance().is_initialized():
            GlobalHydra.instance().clear()
    if schema is None:
        return cfg
    try:
        return schema(cfg)
    except (OmegaConfBaseException, InputError) as error:
        raise RecipeConfigError(_describe(error, overrides)) from error


def _fail(program: str, error: BaseException, overrides: Sequence[str]) -> None:
    if os.environ.get("HYDRA_FULL_ERROR") == "1":
        raise error
    message = str(error) if isinstance(error, RecipeConfigError) else _describe(error, overrides)
    print(f"{program}: error: {message}", file=sys.stderr, flush=True)
    raise SystemExit(2)


def hydra_recipe(config_name: str, *, schema: Callable[[Any], Any] | None = None,
                 config_path: str = "conf") -> Callable[[Callable[[Any], Any]], Callable[[], Any]]:
    """Decorates a recipe's ``main(settings)`` into its Hydra command-line entry point.

    Args:
        config_name: the recipe's yaml in ``config_path`` (without ``.yaml``).
        schema: turns the composed ``DictConfig`` into the recipe's validated settings
            (e.g. :func:`~pamc_torchrl.training.config.evaluate_config`); ``None`` passes the
            ``DictConfig`` itself.
        config_path: the yaml folder, relative to the recipe's file.

    Returns:
        A decorator; the decorated function takes no arguments and reads ``sys.argv`` like
        any ``@hydra.main`` function (multirun, ``--cfg job``, output folders all work).
    """

    def decorate(task: Callable[[Any], Any]) -> Callable[[], Any]:
        import hydra
        from omegaconf.errors import OmegaConfBaseException

        config_dir = (Path(inspect.getfile(task)).resolve().parent / config_path).resolve()
        program = Path(inspect.getfile(task)).name

        def run(cfg: Any) -> Any:
            overrides = _user_overrides(sys.argv[1:])
            try:
                settings = schema(cfg) if schema is not None else cfg
            except (OmegaConfBaseException, InputError) as error:
                _fail(program, RecipeConfigError(_describe(error, overrides)), overrides)
            try:
                return task(settings)
            except InputError as error:
                _fail(program, error, overrides)

        entry = hydra.main(version_base="1.3", config_path=str(config_dir), config_name=config_name)(run)

        @functools.wraps(task)
        def main() -> Any:
            argv = sys.argv[1:]
            if not any(a.split("=", 1)[0].lstrip("+") == "hydra.job.name" for a in argv):
                # Hydra names the job (and its log file) after the task function's module, which is
                # this one: name it after the recipe instead (evaluate.log, not cli.log).
                # First, so that it stays with the other overrides: argparse does not gather
                # overrides written on both sides of a flag (``a=1 --cfg job b=2``).
                sys.argv.insert(1, f"hydra.job.name={Path(program).stem}")
            if not any(a.split("=", 1)[0] in _HYDRA_FLAGS for a in argv) \
                    and not any(a in _MULTIRUN_FLAGS for a in argv):
                try:
                    check_overrides(config_dir, config_name, _user_overrides(argv), schema)
                except RecipeConfigError as error:
                    _fail(program, error, argv)
            return entry()

        main.task = task  # the undecorated function, for tests and notebooks
        return main

    return decorate


def _user_overrides(argv: Sequence[str]) -> list[str]:
    """The ``key=value`` overrides of a command line (Hydra's own ``hydra.*`` ones excluded)."""
    return [a for a in argv if "=" in a and not a.startswith("-") and not a.lstrip("+~").startswith("hydra.")]
