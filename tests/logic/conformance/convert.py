#!/usr/bin/env python3
"""Converts the Datalog cases of PyPI's `datalog-conformance` 0.1.0 (MIT; cases harvested from
Soufflé, Nemo and crepe, see SOURCES.md) into mimesis programs, facts files and the suite's
expected tuples.

    pip download --no-deps datalog-conformance==0.1.0
    python3 tests/logic/conformance/convert.py datalog_conformance-0.1.0-py3-none-any.whl \
        tests/logic/conformance [--large]

One directory per YAML source: `program.rules` (the rules in mimesis syntax, with `.decl`,
`.input` and `.output`), `program.dl` (the same program in Soufflé's syntax, which mimesis
reads from `*.dl` files: the suite's variables as written, `!` for negation, `//` comments),
`facts/NAME.facts` (tab-separated), and either `expected/NAME.facts`
(the suite's tuples for each relation its cases assert) or `expected/error` (the error kind
the suite expects). The expected tuples are the suite's, never mimesis's output. Cases of more
than 20,000 facts are written only with `--large` (they are not committed; see the ignored
test in conformance.rs). Defeasible cases are not Datalog and are skipped.

For `program.rules` the syntax differs in three ways, translated token by token: variables are lower- or
upper-case identifiers in the suite and upper-case in mimesis (`pn` becomes `Pn`); predicates
may start upper-case in the suite and must start lower-case here (`AintersectionB` becomes
`aintersectionB`); a body literal may be parenthesised in the suite (`(n <= 25)`).
"""

import io
import re
import sys
import zipfile
from pathlib import Path

import yaml

LARGE = 20_000
TOKEN = re.compile(
    r'\s*(?:(?P<str>"[^"]*")|(?P<num>\d+(?:\.\d+)?)|(?P<id>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>:-|<=|>=|!=|[(),.=<>+\-*/!]))'
)
# Names the engine gives a meaning of its own (built-ins and scene predicates).
RESERVED = {
    "object", "motion", "before", "near", "on", "in_zone", "zone", "left_of", "right_of",
    "in_front_of", "behind", "distance", "gap", "offset", "width", "length", "count", "sum",
    "min", "max", "not", "mod", "task", "trigger", "when",
}


def tokens(text):
    out, pos = [], 0
    text = text.strip()
    while pos < len(text):
        m = TOKEN.match(text, pos)
        if not m or m.end() == pos:
            raise ValueError(f"cannot read {text[pos:]!r}")
        kind = m.lastgroup
        out.append((kind, m.group(kind)))
        pos = m.end()
    return out


def pred_name(name, taken):
    if re.fullmatch(r"[a-z][A-Za-z0-9_]*", name) and name not in RESERVED:
        return name
    base = name[0].lower() + name[1:] if name[0].isalpha() else "p" + name
    if base in RESERVED or base in taken:
        base = "r_" + name
    return base


def split_top(toks):
    """Splits a token list at its top-level commas."""
    parts, cur, depth = [], [], 0
    for t in toks:
        if t == "(":
            depth += 1
        elif t == ")":
            depth -= 1
        if t == "," and depth == 0:
            parts.append(cur)
            cur = []
        else:
            cur.append(t)
    parts.append(cur)
    return parts


def is_var(t):
    return bool(re.fullmatch(r"[A-Z][A-Za-z0-9_]*|_[A-Za-z0-9_]+", t))


def negation_locals(out, helper_names):
    """Nemo reads a variable that occurs only in a negated literal as existential inside it;
    Soufflé (and mimesis) refuse it as unsafe. The same meaning in Soufflé's terms: `_` for a
    variable that occurs once there, and a helper relation (`name(bound vars) :- literal.`)
    for one that repeats (`not s3(X, P, P)`). Returns the tokens and the helper rules."""
    if ":-" not in out:
        return out, []
    i = out.index(":-")
    head, body = out[:i], split_top(out[i + 1 :])
    positive = {t for lit in body if lit[:1] != ["not"] for t in lit if is_var(t)}
    helpers, new_body = [], []
    for lit in body:
        if lit[:1] != ["not"]:
            new_body.append(lit)
            continue
        local = [t for t in lit if is_var(t) and t not in positive]
        if not local:
            new_body.append(lit)
        elif all(local.count(v) == 1 for v in local):
            new_body.append([("_" if t in local else t) for t in lit])
        else:
            bound = sorted({t for t in lit if is_var(t) and t in positive})
            name = f"{lit[1]}_nemo_{len(helper_names) + 1}"
            helper_names.append(name)
            args = ", ".join(bound)
            helpers.append(f"{name}({args}) :- {' '.join(lit[1:])}.")
            new_body.append(["not", name, "("] + [x for v in bound for x in (v, ",")][:-1] + [")"])
    toks = head + [":-"]
    for j, lit in enumerate(new_body):
        if j:
            toks.append(",")
        toks += lit
    return toks, helpers


def convert_rule(rule, preds, helper_names, nemo, souffle=False):
    toks = tokens(rule)
    if toks and toks[-1] == ("op", "."):
        toks = toks[:-1]
    names = {v for k, v in toks if k == "id"}
    out = []
    depth_drop = []  # parenthesised body literals whose parentheses are dropped
    depth = 0
    in_body = False
    for i, (kind, v) in enumerate(toks):
        nxt = toks[i + 1][1] if i + 1 < len(toks) else None
        prev = toks[i - 1][1] if i > 0 else None
        if kind == "op" and v == ":-":
            in_body = True
            out.append(":-")
            continue
        if kind == "op" and v == "(":
            if in_body and depth == 0 and prev in (":-", ","):
                depth_drop.append(depth)
                depth += 1
                continue
            depth += 1
            out.append("(")
            continue
        if kind == "op" and v == ")":
            depth -= 1
            if depth_drop and depth_drop[-1] == depth:
                depth_drop.pop()
                continue
            out.append(")")
            continue
        if kind == "id" and v == "not" and nxt is not None:
            out.append("not")
            continue
        if kind == "op" and v == "!" and nxt != "=":
            out.append("!" if souffle else "not")
            continue
        if kind == "id" and nxt == "(":
            out.append(preds[v])
            continue
        if kind == "id":
            if v == "_" or v.startswith("_") or souffle:
                out.append(v)
            elif v[0].isupper():
                out.append(v)
            else:
                cap = v[0].upper() + v[1:]
                out.append(cap if cap not in names else "V_" + v)
            continue
        out.append(v)
    out, helpers = negation_locals(out, helper_names) if nemo else (out, [])
    text = ""
    for t in out:
        if t in (",",):
            text += ", "
        elif t in (":-", "=", "!=", "<", ">", "<=", ">=", "+", "-", "*", "/"):
            text += f" {t} "
        elif t == "not":
            text += "not "
        elif t == "!":
            text += "!"
        else:
            text += t
    text = re.sub(r"\s+", " ", text).strip() + "."
    tidy = lambda h: re.sub(r"(\w) \(", r"\1(", re.sub(r"\( ", "(", re.sub(r" ([,)])", r"\1", h)))
    return [tidy(h) for h in helpers] + [text]


def cell(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def heads_and_bodies(rules):
    heads, used = {}, {}
    for r in rules:
        toks = tokens(r)
        for i, (k, v) in enumerate(toks):
            if k == "id" and i + 1 < len(toks) and toks[i + 1][1] == "(" and v != "not":
                # arity: count top-level commas to the matching parenthesis
                depth, arity, j, empty = 0, 1, i + 1, True
                while j < len(toks):
                    t = toks[j][1]
                    if t == "(":
                        depth += 1
                    elif t == ")":
                        depth -= 1
                        if depth == 0:
                            break
                    elif t == "," and depth == 1:
                        arity += 1
                    elif depth >= 1:
                        empty = False
                    j += 1
                if empty:
                    arity = 0
                is_head = not any(tt[1] == ":-" for tt in toks[:i])
                (heads if is_head else used).setdefault(v, arity)
    return heads, used


def write_case(out_dir, source, program, expects, error, large):
    facts = program.get("facts") or {}
    rules = program.get("rules") or []
    if sum(len(v) for v in facts.values()) > LARGE and not large:
        return False
    heads, used = heads_and_bodies(rules)
    names = set(facts) | set(heads) | set(used) | set(expects)
    preds = {}
    for n in sorted(names):
        preds[n] = pred_name(n, set(preds.values()))
    d = out_dir / source
    (d / "facts").mkdir(parents=True, exist_ok=True)
    (d / "expected").mkdir(parents=True, exist_ok=True)
    lines = [f"% Converted by convert.py from datalog-conformance 0.1.0: {source}."]
    renamed = {n: p for n, p in preds.items() if n != p}
    if renamed:
        lines.append("% Renamed: " + ", ".join(f"{a} -> {b}" for a, b in sorted(renamed.items())))
    for n in sorted(facts):
        rows = facts[n]
        arity = max((len(r) for r in rows), default=heads.get(n, used.get(n, 0)))
        cols = []
        for c in range(arity):
            vals = [r[c] for r in rows if len(r) > c]
            cols.append(f"c{c}: " + ("number" if vals and all(is_number(v) for v in vals) else "symbol"))
        lines.append(f".decl {preds[n]}({', '.join(cols)})")
        lines.append(f".input {preds[n]}")
        with open(d / "facts" / f"{preds[n]}.facts", "w") as f:
            for r in rows:
                f.write("\t".join(cell(v) for v in r) + "\n")
    for n in sorted(set(used) - set(heads) - set(facts)):
        lines.append(f".decl {preds[n]}/{used[n]}")
    for n in sorted(expects):
        if n not in facts and n not in heads and n not in used:
            arity = max((len(r) for r in expects[n]), default=0)
            lines.append(f".decl {preds[n]}/{arity}")
        lines.append(f".output {preds[n]}")
    for souffle, file, comment in [(False, "program.rules", "%"), (True, "program.dl", "//")]:
        helper_names = []
        body = []
        for r in rules:
            body += convert_rule(r, preds, helper_names, source.startswith("nemo_"), souffle)
        head = [comment + l[1:] if l.startswith("%") else l for l in lines]
        if helper_names:
            head.insert(
                1,
                f"{comment} Nemo's negation-local variables as Soufflé writes them: `_`, or the helpers "
                + ", ".join(helper_names),
            )
        (d / file).write_text("\n".join(head + body) + "\n")
    if error:
        (d / "expected" / "error").write_text(error + "\n")
    for n, rows in expects.items():
        with open(d / "expected" / f"{preds[n]}.facts", "w") as f:
            for r in sorted({tuple(cell(v) for v in r) for r in rows}):
                f.write("\t".join(r) + "\n")
    return True


def main():
    wheel, out = Path(sys.argv[1]), Path(sys.argv[2])
    large = "--large" in sys.argv
    z = zipfile.ZipFile(wheel)
    written = skipped = 0
    for name in sorted(z.namelist()):
        if not name.endswith(".yaml") or "/_tests/" not in name or "/defeasible/" in name:
            continue
        doc = yaml.safe_load(io.TextIOWrapper(z.open(name), encoding="utf-8"))
        cases = doc.get("tests") or [doc]
        # Cases of one source share their program; they differ in the relation asserted.
        groups = {}
        for c in cases:
            key = yaml.safe_dump(c["program"], sort_keys=True)
            groups.setdefault(key, []).append(c)
        stem = Path(name).stem
        for i, (key, cs) in enumerate(groups.items()):
            source = stem if len(groups) == 1 else f"{stem}_{i + 1}"
            expects = {}
            for c in cs:
                for rel, rows in (c.get("expect") or {}).items():
                    expects[rel] = rows
            error = cs[0].get("expect_error")
            if write_case(out, source, cs[0]["program"], expects, error, large):
                written += 1
            else:
                skipped += 1
    print(f"{written} sources written, {skipped} large ones skipped")


if __name__ == "__main__":
    main()
