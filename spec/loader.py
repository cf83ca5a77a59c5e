"""Mission files (YAML) → :class:`spec.model.Mission`, with every error located.

The format is documented in ``docs/spec-format.md``. Loading is total: it returns a Mission or
raises one :class:`SpecError` naming file, line, column and field.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

from spec import yaml_fields as fields
from spec.errors import Location, SpecError
from spec.expr import BOOL, EnumType, Expr, IntType, Type, Value, mentioned, parse_expr
from spec.model import (
    DECISION_PRIMITIVES,
    Contract,
    Invariant,
    Mission,
    OutcomeRates,
    Row,
    RowKind,
    Variable,
    VarType,
)
from spec.properties import Property, parse_formula, run_atom_types
from spec.rates import read_outcome_rates
from spec.yaml_source import (
    LoadTimedOut,
    YMap,
    YNode,
    YScalar,
    YSeq,
    parse_yaml,
    read_yaml_file,
)
from spec.yaml_source import kind_of as _kind

__all__ = ["MAX_INT_RANGE", "MAX_ROWS", "load_mission", "load_mission_text"]

MAX_ROWS = 100_000
MAX_INT_RANGE = 1_000_000
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_PRIMITIVE = re.compile(r"^[A-Z][A-Z0-9_]*$")
_RESERVED = {"and", "or", "not", "implies", "true", "false", "old"}
_TERMINALS = {"GOAL": RowKind.GOAL, "GIVEUP": RowKind.GIVEUP}

_TOP_KEYS = {"mission", "description", "vars", "goal", "invariants", "rows", "rates", "durations",
             "giveup", "properties"}
_VAR_KEYS = {"type", "init", "physical", "values", "min", "max", "doc"}
_ROW_KEYS = {
    "id", "primitive", "param", "pre", "post", "on_fail", "ok_if", "fail_if", "giveup",
    "decision", "ok", "fail", "retries", "exhausted", "rates", "duration", "note",
}
_TERMINAL_KEYS = {"id", "primitive", "note"}
_GIVEUP_ROW_KEYS = _TERMINAL_KEYS | {"giveup"}
_PROPERTY_KEYS = {"formula", "fair", "doc"}


def load_mission(path: str | Path, deadline: float | None = None) -> Mission:
    """Load a mission file; raises :class:`SpecError` on any problem with it, and
    :class:`~spec.yaml_source.LoadTimedOut` once ``deadline`` (a ``time.perf_counter()``
    reading) has passed (checked every few hundred YAML nodes and rows)."""
    return _MissionBuilder(str(path), deadline).build(read_yaml_file(path, deadline))


def load_mission_text(text: str | bytes, file: str = "<text>") -> Mission:
    """Load a mission from YAML text (``file`` names it in errors)."""
    return _MissionBuilder(file).build(parse_yaml(text, file))


def _row_name(item: YNode, index: int) -> str:
    """How errors name a row: by its id and primitive, ``row 10 (CHANGE)``, as the analysis
    and campaigns do; by list position (``rows[3]``) only while its id is unreadable."""
    if isinstance(item, YMap):
        raw_id, raw_prim = item.get("id"), item.get("primitive")
        rid = raw_id.value if isinstance(raw_id, YScalar) else None
        if isinstance(rid, int) and not isinstance(rid, bool):
            prim = raw_prim.value if isinstance(raw_prim, YScalar) else None
            return f"row {rid} ({prim})" if isinstance(prim, str) else f"row {rid}"
    return f"rows[{index}]"


class _MissionBuilder:
    def __init__(self, file: str, deadline: float | None = None) -> None:
        self.file = file
        self.deadline = deadline
        # text, old() allowed, the variables' types -> its expression: a large table repeats
        # a few contract texts thousands of times, and an expression holds no location (a
        # text that does not parse raises before anything is kept)
        self.parsed: dict[tuple[str, bool, int], Expr] = {}
        self.types_seen: dict[int, object] = {}  # keeps each keyed types map alive (ids unique)

    # ------------------------------------------------------------ small readers

    def err(self, node: YNode | Location, field: str, message: str) -> SpecError:
        loc = node if isinstance(node, Location) else node.loc
        return SpecError(loc, field, message)

    # (spec.yaml_fields reads every YAML file's fields; a scalar is asked for first, so a
    # list where text belongs says "expected a single value, found a list")

    def mapping(self, node: YNode, field: str) -> YMap:
        return fields.as_map(node, field)

    def seq(self, node: YNode, field: str) -> YSeq:
        return fields.as_seq(node, field)

    def scalar(self, node: YNode, field: str) -> YScalar:
        return fields.as_scalar(node, field)

    def text(self, node: YNode, field: str) -> str:
        return fields.scalar_str(self.scalar(node, field), field, non_empty=False)

    def integer(self, node: YNode, field: str) -> int:
        return fields.scalar_int(self.scalar(node, field), field)

    def boolean(self, node: YNode, field: str) -> bool:
        return fields.scalar_bool(self.scalar(node, field), field)

    def number(self, node: YNode, field: str) -> float:
        return fields.scalar_float(self.scalar(node, field), field)

    def check_keys(self, node: YMap, allowed: set[str], field: str) -> None:
        fields.check_keys(node, allowed, field)

    def required(self, node: YMap, key: str, field: str) -> YNode:
        value = node.get(key)
        if value is None:
            raise self.err(node, f"{field}.{key}" if field else key, "missing required field")
        return value

    def contract(
        self, node: YNode, field: str, types: dict[str, Type | IntType], allow_old: bool = False
    ) -> Contract:
        s = self.scalar(node, field)
        if isinstance(s.value, bool):
            text = "true" if s.value else "false"
        elif isinstance(s.value, str):
            text = s.value
        else:
            raise self.err(node, field, f"expected an expression, found {_kind(node)}")
        key = (text, allow_old, id(types))
        expr = self.parsed.get(key)
        if expr is None:
            loc = s.loc if s.plain else s.loc.shifted(1)
            expr = self.parsed[key] = parse_expr(text, types, loc, field, allow_old=allow_old)
            self.types_seen[id(types)] = types
        return Contract(expr, text, s.loc, field)

    # ------------------------------------------------------------ the mission

    def build(self, root: YNode) -> Mission:
        top = self.mapping(root, "")
        self.check_keys(top, _TOP_KEYS, "")
        name_node = self.required(top, "mission", "")
        name = self.text(name_node, "mission")
        if not _IDENT.match(name):
            raise self.err(name_node, "mission", "the name must be an identifier")
        description = ""
        if (d := top.get("description")) is not None:
            description = self.text(d, "description")
        variables = self.variables(self.required(top, "vars", ""))
        types: dict[str, Type | IntType] = {v.name: v.type for v in variables}
        rates = self.primitive_rates(top.get("rates"))
        durations = self.primitive_durations(top.get("durations"))
        rows = self.rows(self.required(top, "rows", ""), types, variables, rates, durations)
        used = {r.primitive for r in rows}
        for key in ("rates", "durations"):  # a typo here would silently change nothing
            node = top.get(key)
            if isinstance(node, YMap):
                for k, _ in node.items:
                    if str(k.value) not in used:
                        raise self.err(k, f"{key}.{k.value}", f"no row runs primitive "
                                       f"{k.value!r} (the table has: {', '.join(sorted(used))})")
        goal = None
        if (g := top.get("goal")) is not None:
            goal = self.contract(g, "goal", types)
        invariants = self.invariants(top.get("invariants"), types)
        giveup_condition = None
        if (gc := top.get("giveup")) is not None:
            giveup_condition = self.contract(gc, "giveup", types)
        properties = self.properties(top.get("properties"), types, rows)
        return Mission(
            name=name,
            variables=variables,
            rows=rows,
            source=self.file,
            loc=top.loc,
            goal=goal,
            invariants=invariants,
            description=description,
            giveup_condition=giveup_condition,
            properties=properties,
        )

    def variables(self, node: YNode) -> tuple[Variable, ...]:
        if isinstance(node, YScalar) and node.value is None:
            return ()
        vmap = self.mapping(node, "vars")
        out: list[Variable] = []
        for key, spec in vmap.items:
            name = str(key.value)
            field = f"vars.{name}"
            if not _IDENT.match(name) or name in _RESERVED:
                raise self.err(key, field, "a variable name must be an identifier, not a keyword")
            out.append(self.variable(name, spec, field))
        names = {v.name for v in out}
        for v in out:
            if isinstance(v.type, EnumType):
                for value in v.type.values:
                    if value in names:
                        raise self.err(
                            v.loc, f"vars.{v.name}.values",
                            f"enum value '{value}' has the name of a variable",
                        )
        return tuple(out)

    def variable(self, name: str, node: YNode, field: str) -> Variable:
        spec = self.mapping(node, field)
        self.check_keys(spec, _VAR_KEYS, field)
        tname = self.text(self.required(spec, "type", field), f"{field}.type")
        init_node = self.required(spec, "init", field)
        physical = False
        if (p := spec.get("physical")) is not None:
            physical = self.boolean(p, f"{field}.physical")
        vtype: VarType
        init: Value
        if tname == "bool":
            for bad in ("values", "min", "max"):
                if spec.get(bad) is not None:
                    raise self.err(spec.key_loc(bad), f"{field}.{bad}", "not allowed for a bool")
            vtype, init = BOOL, self.boolean(init_node, f"{field}.init")
        elif tname == "int":
            if spec.get("values") is not None:
                raise self.err(spec.key_loc("values"), f"{field}.values", "not allowed for an int")
            lo = self.integer(self.required(spec, "min", field), f"{field}.min")
            hi = self.integer(self.required(spec, "max", field), f"{field}.max")
            if lo > hi:
                raise self.err(spec.get("max") or spec, f"{field}.max", f"max {hi} < min {lo}")
            if hi - lo > MAX_INT_RANGE:
                raise self.err(spec.get("max") or spec, f"{field}.max", "range too large")
            init = self.integer(init_node, f"{field}.init")
            if not lo <= init <= hi:
                raise self.err(init_node, f"{field}.init", f"{init} is outside {lo}..{hi}")
            vtype = IntType(lo, hi)
        elif tname == "enum":
            vnode = self.seq(self.required(spec, "values", field), f"{field}.values")
            values: list[str] = []
            for i, item in enumerate(vnode.items):
                vf = f"{field}.values[{i}]"
                val = self.text(item, vf)
                if not _IDENT.match(val) or val in _RESERVED:
                    raise self.err(item, vf, "an enum value must be an identifier, not a keyword")
                if val in values:
                    raise self.err(item, vf, f"duplicate value '{val}'")
                values.append(val)
            if not values:
                raise self.err(vnode, f"{field}.values", "an enum needs at least one value")
            init = self.text(init_node, f"{field}.init")
            if init not in values:
                raise self.err(init_node, f"{field}.init", f"'{init}' is not one of {values}")
            vtype = EnumType(tuple(values))
        else:
            raise self.err(spec.get("type") or spec, f"{field}.type",
                           f"unknown type '{tname}' (expected bool, int or enum)")
        return Variable(name, vtype, init, physical, node.loc)

    def rates(self, node: YNode, field: str) -> OutcomeRates:
        return read_outcome_rates(node, field)

    def primitive_rates(self, node: YNode | None) -> dict[str, OutcomeRates]:
        if node is None:
            return {}
        m = self.mapping(node, "rates")
        return {str(k.value): self.rates(v, f"rates.{k.value}") for k, v in m.items}

    def primitive_durations(self, node: YNode | None) -> dict[str, float]:
        if node is None:
            return {}
        m = self.mapping(node, "durations")
        out = {}
        for k, v in m.items:
            d = self.number(v, f"durations.{k.value}")
            if d < 0:
                raise self.err(v, f"durations.{k.value}", "a duration cannot be negative")
            if d > 1e9:  # ~32 years; larger ones overflow expected times (aprim analyze)
                raise self.err(v, f"durations.{k.value}", "a duration above 1e+09 s")
            out[str(k.value)] = d
        return out

    def invariants(self, node: YNode | None, types: dict[str, Type | IntType]) -> tuple[Invariant, ...]:
        if node is None:
            return ()
        out: list[Invariant] = []
        if isinstance(node, YMap):
            for key, value in node.items:
                name = str(key.value)
                out.append(Invariant(name, self.contract(value, f"invariants.{name}", types)))
        else:
            for i, item in enumerate(self.seq(node, "invariants").items):
                out.append(Invariant(f"invariants[{i}]",
                                     self.contract(item, f"invariants[{i}]", types)))
        return tuple(out)

    def properties(self, node: YNode | None, types: dict[str, Type | IntType],
                   rows: tuple[Row, ...]) -> tuple[Property, ...]:
        if node is None:
            return ()
        top = self.mapping(node, "properties")
        budgets = {r.id: r.retries for r in rows if r.retries is not None}
        atoms = run_atom_types(tuple(r.id for r in rows), tuple(r.primitive for r in rows),
                               tuple(r.param for r in rows if r.param is not None), budgets,
                               frozenset(types))
        env: dict[str, Type | IntType] = {**atoms, **types}
        out: list[Property] = []
        for key, value in top.items:
            name = str(key.value)
            field = f"properties.{name}"
            if not _IDENT.match(name):
                raise self.err(key, field, "a property name must be an identifier")
            fair = False
            text_node: YNode = value
            if isinstance(value, YMap):
                self.check_keys(value, _PROPERTY_KEYS, field)
                text_node = self.required(value, "formula", field)
                field = f"{field}.formula"
                if (fn := value.get("fair")) is not None:
                    fair = self.boolean(fn, f"properties.{name}.fair")
            s = self.scalar(text_node, field)
            if not isinstance(s.value, str):
                raise self.err(text_node, field, f"expected a formula, found {_kind(text_node)}")
            loc = s.loc if s.plain else s.loc.shifted(1)
            formula, pattern = parse_formula(s.value, env, loc, field, frozenset(budgets))
            out.append(Property(name, s.value, formula, s.loc, field, fair, pattern))
        return tuple(out)

    # ------------------------------------------------------------ rows

    def rows(
        self,
        node: YNode,
        types: dict[str, Type | IntType],
        variables: tuple[Variable, ...],
        rates: dict[str, OutcomeRates],
        durations: dict[str, float],
    ) -> tuple[Row, ...]:
        seq = self.seq(node, "rows")
        if len(seq.items) > MAX_ROWS:
            raise self.err(seq, "rows", f"more than {MAX_ROWS} rows")
        physical = {v.name for v in variables if v.physical}
        rows: list[Row] = []
        where: dict[int, YNode] = {}
        names: list[str] = []
        for i, item in enumerate(seq.items):
            if self.deadline is not None and i and i % 256 == 0 \
                    and time.perf_counter() >= self.deadline:
                raise LoadTimedOut(item.loc.line)
            name = _row_name(item, i)
            names.append(name)
            row = self.row(item, name, types, physical, rates, durations)
            if row.id in where:
                raise self.err(self.mapping(item, name).get("id") or item,
                               f"{name}.id", f"duplicate row id {row.id}")
            where[row.id] = item
            rows.append(row)
        counts = {k: sum(1 for r in rows if r.kind is k) for k in RowKind}
        if counts[RowKind.START] != 1:
            raise self.err(seq, "rows", f"needs exactly one START row, found {counts[RowKind.START]}")
        for kind, label in ((RowKind.GOAL, "GOAL"), (RowKind.GIVEUP, "GIVEUP")):
            if counts[kind] == 0:
                raise self.err(seq, "rows", f"needs a {label} row")
        giveup_id = next(r.id for r in rows if r.kind is RowKind.GIVEUP)
        out: list[Row] = []
        for i, row in enumerate(rows):
            for name in ("ok", "fail", "exhausted"):
                target = getattr(row, name)
                if target is not None and target not in where:
                    raise self.err(row.loc_of(name), f"{names[i]}.{name}",
                                   f"unknown successor row {target}")
            if row.retries is not None and row.exhausted is None:
                row = _replace_exhausted(row, giveup_id)
            out.append(row)
        return tuple(out)

    def row(
        self,
        node: YNode,
        field: str,
        types: dict[str, Type | IntType],
        physical: set[str],
        rates: dict[str, OutcomeRates],
        durations: dict[str, float],
    ) -> Row:
        m = self.mapping(node, field)
        self.check_keys(m, _ROW_KEYS, field)
        rid = self.integer(self.required(m, "id", field), f"{field}.id")
        if rid < 0:
            raise self.err(m.get("id") or m, f"{field}.id", "row ids are non-negative integers")
        pnode = self.required(m, "primitive", field)
        primitive = self.text(pnode, f"{field}.primitive")
        if not _PRIMITIVE.match(primitive):
            raise self.err(pnode, f"{field}.primitive",
                           "a primitive name is upper case (MOVE_TO, SEARCH, ...)")
        locs = tuple((k.value, v.loc) for k, v in m.items if isinstance(k.value, str))
        if primitive in _TERMINALS:
            allowed = _GIVEUP_ROW_KEYS if primitive == "GIVEUP" else _TERMINAL_KEYS
            for key, _ in m.items:
                if key.value not in allowed:
                    raise self.err(key, f"{field}.{key.value}",
                                   f"a {primitive} row ends the run and takes no {key.value}")
            cond = m.get("giveup")
            return Row(rid, primitive, _TERMINALS[primitive], m.loc, field_locs=locs,
                       giveup_condition=None if cond is None
                       else self.contract(cond, f"{field}.giveup", types))

        decision = primitive in DECISION_PRIMITIVES
        if (d := m.get("decision")) is not None:
            decision = self.boolean(d, f"{field}.decision")
        kind = RowKind.START if primitive == "START" else (
            RowKind.DECISION if decision else RowKind.ACTION)

        def opt_contract(key: str, allow_old: bool = False) -> Contract | None:
            value = m.get(key)
            return None if value is None else self.contract(value, f"{field}.{key}", types, allow_old)

        def opt_int(key: str) -> int | None:
            value = m.get(key)
            return None if value is None else self.integer(value, f"{field}.{key}")

        param = None
        if (p := m.get("param")) is not None:
            ps = self.scalar(p, f"{field}.param")
            param = None if ps.value is None else str(ps.value)
        on_fail = opt_contract("on_fail", allow_old=True)
        if on_fail is not None:
            bad = sorted(mentioned(on_fail.expr) & physical)
            if bad:
                raise self.err(on_fail.loc, f"{field}.on_fail",
                               f"a Fail effect may change knowledge variables only, not physical "
                               f"'{bad[0]}' (a Fail restores the start state)")
        can_give_up = kind is RowKind.ACTION
        if (g := m.get("giveup")) is not None:
            can_give_up = self.boolean(g, f"{field}.giveup")
        retries = opt_int("retries")
        if retries is not None and retries < 0:
            raise self.err(m.get("retries") or m, f"{field}.retries", "a budget cannot be negative")
        exhausted = opt_int("exhausted")
        if exhausted is not None and retries is None:
            raise self.err(m.get("exhausted") or m, f"{field}.exhausted",
                           "'exhausted' needs a retry budget ('retries')")
        row_rates = rates.get(primitive)
        if (r := m.get("rates")) is not None:
            row_rates = self.rates(r, f"{field}.rates")
        duration = durations.get(primitive)
        if (dn := m.get("duration")) is not None:
            duration = self.number(dn, f"{field}.duration")
            if duration < 0:
                raise self.err(dn, f"{field}.duration", "a duration cannot be negative")
            if duration > 1e9:
                raise self.err(dn, f"{field}.duration", "a duration above 1e+09 s")
        return Row(
            id=rid,
            primitive=primitive,
            kind=kind,
            loc=m.loc,
            param=param,
            pre=opt_contract("pre"),
            post=opt_contract("post", allow_old=True),
            on_fail=on_fail,
            ok_if=opt_contract("ok_if"),
            fail_if=opt_contract("fail_if"),
            can_give_up=can_give_up,
            ok=opt_int("ok"),
            fail=opt_int("fail"),
            retries=retries,
            exhausted=exhausted,
            rates=row_rates,
            duration=duration,
            field_locs=locs,
        )


def _replace_exhausted(row: Row, target: int) -> Row:
    from dataclasses import replace

    return replace(row, exhausted=target)
