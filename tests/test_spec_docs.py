"""Every spec field is described (issue 16): descriptions on the pydantic fields, docs/spec.md generated."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ambdesign.gates import definitions
from ambdesign.spec import json_schema

SPEC_MD = Path(__file__).resolve().parents[1] / "docs" / "spec.md"


def _fields(node: dict[str, Any], where: str) -> list[tuple[str, dict[str, Any]]]:
    return [(f"{where}.{k}", v) for k, v in node.get("properties", {}).items()]


def test_every_spec_field_has_a_description() -> None:
    schema = json_schema()
    fields = _fields(schema, "Spec")
    for name, node in schema["$defs"].items():
        fields += _fields(node, name)
    assert len(fields) > 100
    missing = [f for f, prop in fields if not prop.get("description", "").strip()]
    assert not missing, f"fields without a description: {missing}"


def test_spec_page_lists_every_gate_id_with_its_unit() -> None:
    text = SPEC_MD.read_text(encoding="utf-8")
    for gid, d in definitions().items():
        unit = "1 (ratio)" if d.unit == "1" else d.unit
        assert f"| `{gid}` | {unit} |" in text, gid


def test_coefficients_are_typed_as_one_list_or_a_list_of_factors() -> None:
    text = SPEC_MD.read_text(encoding="utf-8")
    assert "| `num` | list of number or list of list of number |" in text
    assert "list of number or list of number" not in text
