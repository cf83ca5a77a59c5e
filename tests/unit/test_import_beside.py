"""A plug-in module beside a binding is the one that binding gets, even when a module of the
same name was imported beside another binding earlier in the process (CI found this: two
tests' ``turn_plugin.py`` in two temporary folders, one pytest worker)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from backends.plugins import import_beside


def _folder(tmp_path: Path, name: str, value: str) -> Path:
    d = tmp_path / name
    d.mkdir()
    (d / "same_named_plugin.py").write_text(f"VALUE = {value!r}\n")
    (d / "m.binding.yaml").write_text("")
    return d / "m.binding.yaml"


def test_each_binding_gets_the_module_beside_it(tmp_path: Path) -> None:
    first = _folder(tmp_path, "a", "first")
    second = _folder(tmp_path, "b", "second")
    try:
        assert import_beside("same_named_plugin", str(first)).VALUE == "first"
        assert import_beside("same_named_plugin", str(second)).VALUE == "second"
        assert import_beside("same_named_plugin", str(first)).VALUE == "first"
    finally:
        sys.modules.pop("same_named_plugin", None)


def test_control_a_plain_import_keeps_the_first_module(tmp_path: Path) -> None:
    """Control: Python's own import caches by name, so without the fix the second binding
    would get the first folder's module."""
    first = _folder(tmp_path, "a", "first")
    second = _folder(tmp_path, "b", "second")
    try:
        sys.path.insert(0, str(first.parent))
        import importlib
        assert importlib.import_module("same_named_plugin").VALUE == "first"
        sys.path[0] = str(second.parent)
        assert importlib.import_module("same_named_plugin").VALUE == "first"
    finally:
        sys.path.remove(str(second.parent))
        sys.modules.pop("same_named_plugin", None)


def test_a_library_module_of_the_same_name_is_not_dropped(tmp_path: Path) -> None:
    """A file named like a module aprim did not import beside a binding (here ``json``)
    does not evict the loaded one."""
    d = tmp_path / "c"
    d.mkdir()
    (d / "json.py").write_text("VALUE = 'shadow'\n")
    binding = d / "m.binding.yaml"
    binding.write_text("")
    assert import_beside("json", str(binding)) is json
