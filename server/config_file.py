"""Loading robot parameters from the command line: a preset, a TOML file and ``--set`` pairs.

A config file names a preset (optional, default ``thesis``) and overrides any field by section::

    preset = "thesis"
    name = "long-spine"

    [geometry]
    spine_length_max_m = 2.4384

    [masses]
    design_load_kg = 0.907

``--set SECTION.FIELD=VALUE`` pairs apply after the file. Values are TOML literals (``0.3``,
``1e-3``, ``"text"``). Every override is validated by ``sim.params``; nothing is half-applied.
"""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sim.params import RobotParams, with_overrides
from sim.presets import preset

__all__ = [
    "ConfigError",
    "RobotConfig",
    "load_robot_config",
    "load_robot_params",
    "parse_set_option",
]


class ConfigError(ValueError):
    """A config file or ``--set`` option that cannot be read; the message says where."""


def parse_set_option(option: str) -> tuple[str, object]:
    """Split ``KEY=VALUE`` and read VALUE as a TOML literal (a bare word stays a string)."""
    key, sep, raw = option.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"--set {option!r}: expected KEY=VALUE, e.g. geometry.base_radius_m=0.3")
    try:
        value: object = tomllib.loads(f"value = {raw.strip()}")["value"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key, value


def _flatten(document: dict[str, object], source: str) -> tuple[str, dict[str, object]]:
    preset_name = "thesis"
    overrides: dict[str, object] = {}
    for key, value in document.items():
        if key == "preset":
            if not isinstance(value, str):
                raise ConfigError(f'{source}: preset must be a string, e.g. preset = "thesis"')
            preset_name = value
        elif isinstance(value, dict):
            for field_name, field_value in value.items():
                if isinstance(field_value, dict):
                    raise ConfigError(f"{source}: [{key}.{field_name}] is not a parameter section")
                overrides[f"{key}.{field_name}"] = field_value
        else:
            overrides[key] = value
    return preset_name, overrides


@dataclass(frozen=True, kw_only=True)
class RobotConfig:
    """A loaded robot and where its parameters came from."""

    params: RobotParams
    preset_name: str
    """The preset the overrides apply to."""
    config_path: Path | None
    overrides: dict[str, object]
    """Dotted key → value as given: the file's, then each ``--set`` (a later one wins)."""


def load_robot_params(config_path: Path | None = None, sets: Sequence[str] = ()) -> RobotParams:
    """The robot's parameters: the file's preset (default ``thesis``), then the file's overrides,
    then each ``--set``. Raises :class:`ConfigError` or :class:`sim.params.ParameterError`."""
    return load_robot_config(config_path, sets).params


def load_robot_config(config_path: Path | None = None, sets: Sequence[str] = ()) -> RobotConfig:
    """As :func:`load_robot_params`, keeping the preset's name and the overrides."""
    preset_name = "thesis"
    overrides: dict[str, object] = {}
    if config_path is not None:
        source = str(config_path)
        try:
            document = tomllib.loads(config_path.read_text(encoding="utf-8"))
        except OSError as exc:
            raise ConfigError(f"cannot read config {source}: {exc.strerror}") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"config {source} is not valid TOML: {exc}") from None
        preset_name, overrides = _flatten(document, source)
    for option in sets:
        key, value = parse_set_option(option)
        overrides[key] = value
    return RobotConfig(
        params=with_overrides(preset(preset_name), overrides),
        preset_name=preset_name,
        config_path=config_path,
        overrides=overrides,
    )
