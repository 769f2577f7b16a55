"""The strict YAML reading of every file cradle reads (workflow configs, data files, the
command line's ``--config`` and ``--config-dir``, :func:`cradle.load_library`): duplicate
keys, YAML 1.1 number spellings, alias bombs, encodings and paths that are not files are
refused with the file and key; and the one-line message of a JSON-schema failure."""

from __future__ import annotations

import copy
import hashlib
import io
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from cradle.errors import CradleInputError

#: A number written as a string: PyYAML reads ``5.5e8`` (no sign in the exponent) as a string.
NUMERIC_STRING_RE = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$")


class _StrictLoader(yaml.SafeLoader):
    """A safe YAML loader for configs, stricter than PyYAML's YAML 1.1 defaults.

    - duplicate mapping keys are refused (PyYAML keeps the last one silently); a merge key
      (``<<: *base``) followed by overrides is the standard way to repeat a block and is accepted;
    - numbers are read as a person reads them: ``5.5e8`` and ``1e-3`` are numbers (YAML 1.1
      reads them as text), while the YAML 1.1 spellings that silently change a value,
      ``0412`` (octal: 266), ``0b101`` and ``1:30`` (sexagesimal: 90), are refused with the key;
    - aliases are bounded: a document may use at most ``MAX_ALIASES`` of them.
    """

    MAX_ALIASES = 200

    def compose_node(self, parent, index):
        if self.check_event(yaml.events.AliasEvent):
            self._aliases = getattr(self, "_aliases", 0) + 1
            if self._aliases > self.MAX_ALIASES:
                event = self.peek_event()
                raise yaml.composer.ComposerError(
                    None, None, f"more than {self.MAX_ALIASES} aliases (an alias bomb?)", event.start_mark
                )
        return super().compose_node(parent, index)


#: Plain scalars YAML 1.1 reads as numbers a person would not: octal, binary, sexagesimal.
_YAML11_ONLY_TAG = "tag:cradle,2024:yaml11-number"
_YAML11_ONLY_RE = re.compile(
    # octal (and a leading zero YAML 1.1 reads as text: 08), binary, sexagesimal as PyYAML reads them
    r"^(?:[-+]?0[0-9_]+|[-+]?0b[01_]+|[-+]?[1-9][0-9_]*(?::[0-5]?[0-9])+"
    r"|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*)$"
)
#: YAML 1.2 floats (PyYAML's 1.1 pattern needs a dot and a signed exponent).
_FLOAT_RE = re.compile(
    r"^[-+]?(?:\.[0-9]+|[0-9][0-9_]*(?:\.[0-9_]*)?)(?:[eE][-+]?[0-9]+)?$|^[-+]?\.(?:inf|Inf|INF)$|^\.(?:nan|NaN|NAN)$"
)
#: YAML 1.2 decimal integers (no leading zero), plus 0o / 0x forms.
_INT_RE = re.compile(r"^(?:[-+]?(?:0|[1-9][0-9_]*)|0o[0-7]+|0x[0-9a-fA-F]+)$")


class _Yaml11Number(str):
    """A plain scalar whose YAML 1.1 reading differs from how it reads; refused by key path."""


_StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag not in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_StrictLoader.add_implicit_resolver(_YAML11_ONLY_TAG, _YAML11_ONLY_RE, list("-+0123456789"))
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:int", _INT_RE, list("-+0123456789"))
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_RE, list("-+0123456789."))


def _construct_int(loader, node):
    text = loader.construct_scalar(node).replace("_", "")
    if text.startswith("0o"):
        return int(text[2:], 8)
    return int(text, 0) if text.startswith("0x") else int(text)


def _construct_float(loader, node):
    text = loader.construct_scalar(node).replace("_", "")
    return float(
        text.replace(".inf", "inf")
        .replace(".Inf", "inf")
        .replace(".INF", "inf")
        .replace(".nan", "nan")
        .replace(".NaN", "nan")
        .replace(".NAN", "nan")
    )


_StrictLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_StrictLoader.add_constructor("tag:yaml.org,2002:float", _construct_float)
_StrictLoader.add_constructor(_YAML11_ONLY_TAG, lambda loader, node: _Yaml11Number(loader.construct_scalar(node)))


def _construct_mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False):
    # Duplicates among the mapping's own keys; keys merged in with `<<:` may be overridden.
    seen: dict[Any, Any] = {}
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, f"a mapping key must be text, got {type(key).__name__}", key_node.start_mark
            ) from None
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"duplicate key {key!r} (first defined at line {seen[key] + 1})",
                key_node.start_mark,
            )
        seen[key] = key_node.start_mark.line
    loader.flatten_mapping(node)
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


#: Values a config may expand to (aliases counted at every use): more is an alias bomb.
MAX_CONFIG_VALUES = 1_000_000


def expanded_size(node: Any, seen: dict | None = None) -> int:
    """How many values ``node`` expands to, aliases counted at each use (shared parts measured once)."""
    seen = {} if seen is None else seen
    nid = id(node)
    if nid in seen:
        return seen[nid]
    seen[nid] = 0  # a cycle adds nothing
    size = 1
    if isinstance(node, Mapping):
        size += sum(expanded_size(v, seen) for v in node.values())
    elif isinstance(node, (list, tuple)):
        size += sum(expanded_size(v, seen) for v in node)
    seen[nid] = size
    return size


def _yaml11_numbers(node: Any, path: str, seen: set):
    """Key paths of YAML 1.1-only number spellings in a loaded document (each shared part once)."""
    if isinstance(node, _Yaml11Number):
        yield path, str(node)
    elif isinstance(node, (Mapping, list)):
        if id(node) in seen:
            return
        seen.add(id(node))
        items = node.items() if isinstance(node, Mapping) else ((f"[{i}]", v) for i, v in enumerate(node))
        for k, v in items:
            sub = k if isinstance(node, list) else (f".{k}" if path else str(k))
            yield from _yaml11_numbers(v, f"{path}{sub}", seen)


def _yaml11_reading(text: str) -> str:
    t = text.replace("_", "")
    sign = -1 if t.startswith("-") else 1
    t = t.lstrip("+-")
    if t.startswith("0b"):
        return str(sign * int(t[2:], 2))
    if ":" in t:
        value = 0.0
        for part in t.split(":"):
            value = value * 60 + float(part)
        return f"{sign * value:g}"
    if set(t) - set("01234567"):
        return f"text; YAML 1.2 reads {int(t) * sign}"
    return str(sign * int(t, 8))


def load_yaml_strict(path: str | Path, key: str | None = None) -> dict:
    """Read a YAML mapping strictly (see :class:`_StrictLoader`); errors name the file and key.

    ``key`` (a config key or argument, e.g. ``materials_file``) names a refusal of the file as a
    whole (missing, a directory, not UTF-8, not YAML); a refusal inside it names its key path.
    """
    path = Path(path)
    return _parse(_read_text(path, key), path, key)


def _refusal(path: Path, key: str | None, message: str) -> CradleInputError:
    return CradleInputError(key, f"{path}: {message}") if key else CradleInputError(str(path), message)


def _read_text(path: Path, key: str | None) -> str:
    if path.is_dir():
        raise _refusal(path, key, "is a directory, not a YAML file")
    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read()
    except FileNotFoundError:
        raise _refusal(path, key, "file not found") from None
    except PermissionError:
        raise _refusal(path, key, "cannot be read (permission denied)") from None
    except UnicodeDecodeError as exc:
        raise _refusal(
            path,
            key,
            f"is not UTF-8 text (byte {exc.object[exc.start : exc.start + 1]!r} at offset "
            f"{exc.start}); save the file as UTF-8",
        ) from None
    except OSError as exc:
        raise _refusal(path, key, f"cannot be read: {exc.strerror or exc}") from None


def _parse(text: str, path: Path, key: str | None) -> dict:
    stream = io.StringIO(text)
    stream.name = str(path)  # the marks of a YAML error name the file
    try:
        data = yaml.load(stream, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        raise _refusal(path, key, f"is not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise _refusal(path, key, "must hold a mapping at the top level")
    if expanded_size(data) > MAX_CONFIG_VALUES:
        raise _refusal(
            path, key, f"expands to more than {MAX_CONFIG_VALUES:,} values through YAML aliases (an alias bomb?)"
        )
    for where, number in _yaml11_numbers(data, "", set()):
        reading = _yaml11_reading(number)
        what = (
            f"is {reading.replace(';', ' in YAML 1.1;', 1)} (ambiguous)"
            if reading.startswith("text")
            else f"is a YAML 1.1 number ({reading}), not what it looks like"
        )
        raise CradleInputError(
            where,
            f"{number!r} {what}; write the number without a leading zero or ':' (or quote it if it is text) [{path}]",
        )
    return data


#: Parsed files by the SHA-256 of their text (a parse depends on the text only; refusals,
#: which name the path, are not kept).
_PARSED: dict[str, dict] = {}


def load_yaml_cached(path: str | Path, key: str | None = None) -> dict:
    """:func:`load_yaml_strict`, parsed once per distinct content: validating many configs (a
    fuzzer, a Snakefile parsed per job, a command per call) re-reads the same data files. The
    file is read every time, so an edit is seen whatever its time stamp says."""
    path = Path(path)
    text = _read_text(path, key)
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    if digest not in _PARSED:
        _PARSED[digest] = _parse(text, path, key)
    return copy.deepcopy(_PARSED[digest])


def check_config_files(paths: Sequence[str | Path]) -> None:
    """Re-read config files strictly: Snakemake's own loader silently merges duplicate keys."""
    for p in paths:
        load_yaml_strict(p)
