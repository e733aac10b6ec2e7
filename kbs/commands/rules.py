"""``cogmap rules``: list, show, check and copy the rule base (``docs/rules.md``).

    cogmap rules list                      # every rule and rule-file entry, with file:line
    cogmap rules show normal               # one band, policy, profile, file or engine rule
    cogmap rules check --rules my_rules/   # every problem as file:line: what to change
    cogmap rules init my_rules/            # copy the defaults to edit
    cogmap rules graph -o rules.png        # the rule network (.png, .dot or .md)

``--rules DIR`` (or ``$COGMAP_RULES``) selects the rule base, as for every command. Exit
codes: 0 ok, 2 broken rules (``check``) or bad input.
"""

from __future__ import annotations

import sys


def register(subparsers) -> None:
    from kbs.rulebase import add_rules_argument

    p = subparsers.add_parser(
        "rules", help="list, show, check or copy the rule base (rules/*.toml)",
        description="The rule base is data: TOML files a domain expert edits (docs/rules.md). "
                    "List its rules, show one, check edits, or copy the defaults to edit.")
    sub = p.add_subparsers(dest="rules_command", metavar="ACTION")
    pl = sub.add_parser("list", help="every engine rule and rule-file entry, with file:line")
    add_rules_argument(pl)
    ps = sub.add_parser("show", help="one entry (band, policy, profile, file or engine rule) "
                                     "with its text from the rule file")
    ps.add_argument("name", nargs="?", default=None,
                    help="a band (normal), policy, profile, file (directions) or engine rule "
                         "(classify_turn); all files when omitted")
    add_rules_argument(ps)
    pc = sub.add_parser("check", help="report every problem (file:line: what to change); "
                                      "exit 2 if any")
    add_rules_argument(pc)
    pg = sub.add_parser("graph", help="the rule network: for each engine rule the facts it "
                                      "consumes and produces and the rule-file entries it reads")
    pg.add_argument("-o", "--output", required=True, metavar="FILE",
                    help="rules.png (Graphviz dot if installed, else OpenCV), rules.dot or "
                         "rules.md")
    add_rules_argument(pg)
    pi = sub.add_parser("init", help="copy the default rule files into DIR to edit them")
    pi.add_argument("dir", metavar="DIR")
    pi.add_argument("--force", action="store_true", help="overwrite rule files already in DIR")
    p.set_defaults(func=run, _rules_parser=p)


def run(args) -> int:
    action = getattr(args, "rules_command", None)
    if action is None:
        args._rules_parser.print_help()
        return 2
    return {"list": _list, "show": _show, "check": _check, "init": _init,
            "graph": _graph}[action](args)


def _graph(args) -> int:
    from kbs.rule_network import write
    from kbs.rulebase import load_rules

    print(write(args.output, load_rules(args.rules)))
    return 0


def _check(args) -> int:
    from kbs.rulebase import FILES, check_rules, resolve_rules_dir

    problems = check_rules(args.rules)
    path, _ = resolve_rules_dir(args.rules)
    if problems:
        for f, ln, msg in problems:
            print(f"{f}:{ln}: {msg}" if ln else f"{f}: {msg}", file=sys.stderr)
        print(f"cogmap rules check: {len(problems)} problem{'s' * (len(problems) != 1)} in "
              f"{path}; nothing will be derived with these rules until they are fixed",
              file=sys.stderr)
        return 2
    from kbs.rulebase import load_rules
    rb = load_rules(args.rules)
    print(f"ok: {path} ({len(FILES)} files, {len(rb.bands)} bands, {len(rb.policies)} "
          f"policies, {len(rb.profiles)} profiles); rule set {rb.hash[:12]}")
    return 0


def _init(args) -> int:
    import shutil
    from pathlib import Path

    from kbs.errors import UserError
    from kbs.rulebase import FILES, default_rules_dir

    dst = Path(args.dir)
    src = default_rules_dir()
    if dst.exists() and not dst.is_dir():
        raise UserError(f"{dst} is a file, not a directory; give a directory for the rule "
                        "files (it is created when missing)")
    existing = [f for f in FILES if (dst / f).exists()]
    if existing and not args.force:
        raise UserError(f"{dst} already holds {', '.join(existing)}; pass --force to "
                        "overwrite them or choose an empty directory")
    try:
        dst.mkdir(parents=True, exist_ok=True)
        for f in FILES:
            if (dst / f).exists() and not (dst / f).is_file():
                raise UserError(f"{dst / f} is not a regular file; remove it first")
            shutil.copyfile(src / f, dst / f)
    except OSError as e:
        raise UserError(f"cannot write the rule files into {dst}: {e.strerror or e}; choose "
                        "another directory") from None
    print(f"copied {len(FILES)} rule files to {dst}; edit them, run "
          f"`cogmap rules check --rules {dst}`, then use `--rules {dst}` "
          f"(or export COGMAP_RULES={dst})")
    return 0


def _entries(rb):
    """(name, kind, file, key, summary) for every rule-file entry."""
    out = []
    r = rb.data["routing.toml"]["routing"]
    for key in ("k", "tolerance", "turning_threshold_deg", "prefer"):
        out.append((key, "routing", "routing.toml", f"routing.{key}", f"{key} = {r[key]!r}"))
    for b in rb.bands:
        words = b.right if b.right == b.left else f"{b.right} / {b.left}"
        i = next(i for i, x in enumerate(rb.data["directions.toml"]["band"])
                 if float(x["min_deg"]) == b.min_deg)
        out.append((b.name, "band", "directions.toml", f"band[{i}]",
                    f"|angle| in {b.interval()}: {words}{' (merged into go N m)' if b.merge else ''}"))
    from kbs.rulebase import DECISION_DEFAULTS

    dd = rb.data["directions.toml"].get("decisions", {})
    for key in DECISION_DEFAULTS:
        out.append((key, "decisions", "directions.toml", f"decisions.{key}",
                    f"{key} = {rb.decision(key):g}" + ("" if key in dd else " (default)")))
    kinds, within = rb.landmarks
    lm = rb.data["directions.toml"].get("landmarks", {})
    out.append(("landmarks", "landmarks", "directions.toml", "landmarks",
                f"kinds = {list(kinds)!r}, within_m = {within:g}, "
                f"not_tags = {list(rb.landmark_not_tags)!r}, "
                f"unique = {str(rb.landmark_names[0]).lower()}, "
                f"min_ocr_confidence = {rb.landmark_names[1]:g}"
                + ("" if lm else " (default)")))
    texts = rb.data["directions.toml"]["text"]
    for key in texts:   # every wording the file gives (rules check has vetted the keys)
        if isinstance(texts[key], str):
            out.append((f"text.{key}", "text", "directions.toml", f"text.{key}",
                        repr(texts[key])))
    d = rb.doors
    for key in ("last_corridor", "ignore_tags", "arrival", "arrival_without_door"):
        if key in d:
            out.append((key, "doors", "doors.toml", f"doors.{key}", f"{key} = {d[key]!r}"))
    for i, p in enumerate(rb.policies):
        who = (f"only {', '.join(p.profiles)}" if p.profiles else "everyone") + \
              (f" except {', '.join(p.except_profiles)}" if p.except_profiles else "")
        what = {"forbid": "forbid", "one_way": f"one-way {p.direction}",
                "penalise": f"penalise x{p.penalty_factor:g} + {p.penalty_m:g} m"}[p.action]
        sel = (f"tag {p.tag}" if p.tag else "") + \
              (" where " + ", ".join(f"{k}={v!r}" for k, v in p.where) if p.where else "")
        out.append((p.name, "policy", "policies.toml", f"policy[{i}]",
                    f"{what} {p.applies_to}s with {sel.strip()} ({who})"))
    for name, p in rb.profiles.items():
        default = " (default)" if name == rb.default_profile else ""
        out.append((name, "profile", "profiles.toml", f"profile.{name}",
                    f"min clear width {p.min_clear_width_m:g} m{default}"
                    + (f": {p.description}" if p.description else "")))
    return out


def _list(args) -> int:
    from kbs.engine import RULE_DOCS
    from kbs.rulebase import load_rules

    rb = load_rules(args.rules)
    print(f"Rule base {rb.dir} (rule set {rb.hash[:12]})")
    current = None
    for name, kind, file, key, summary in _entries(rb):
        if file != current:
            current = file
            print(f"\n{rb.display(file)}")
        print(f"  {kind:9s} {name:22s} {summary}  [line {rb.line(file, key) or '?'}]")
    print("\nEngine rules (kbs/engine.py), in the order they fire; parameters from:")
    for name, (what, params) in RULE_DOCS.items():
        srcs = ", ".join(rb.source(f, k) for f, k in params) or "-"
        print(f"  {name:22s} {what}  [{srcs}]")
    if rb.expert_rules:
        print(f"\nRules an expert added ({rb.display('expert.toml')}):")
        for r in rb.expert_rules:
            print(f"  {r.kind:9s} {r.name:22s} [{r.source}]")
    return 0


def _file_block(rb, file: str, key: str | None) -> list[str]:
    """The lines of ``file`` for the table at ``key`` (to the next table), numbered."""
    text = rb.files[file].read_text(encoding="utf-8").splitlines()
    if key is None:
        lo, hi = 1, len(text)
    else:
        lo = rb.line(file, key) or 1
        hi = lo
        while hi < len(text) and not text[hi].lstrip().startswith("["):
            hi += 1
        while hi > lo and not text[hi - 1].strip():
            hi -= 1
    return [f"{n:4d}  {text[n - 1]}" for n in range(lo, hi + 1)]


def _show(args) -> int:
    from kbs.engine import RULE_DOCS
    from kbs.errors import UserError
    from kbs.rulebase import FILES, load_rules

    rb = load_rules(args.rules)
    name = args.name
    if name is None:
        for f in FILES:
            print(f"# {rb.display(f)}")
            print("\n".join(_file_block(rb, f, None)))
            print()
        return 0
    stem = name[:-5] if name.endswith(".toml") else name
    if f"{stem}.toml" in FILES:
        f = f"{stem}.toml"
        print(f"# {rb.display(f)}")
        print("\n".join(_file_block(rb, f, None)))
        return 0
    if name in RULE_DOCS:
        what, params = RULE_DOCS[name]
        print(f"engine rule {name} (kbs/engine.py): {what}")
        for f, k in params:
            print(f"\n# {rb.source(f, k)}")
            table = k.split(".")[0]
            whole = table in ("band", "policy", "profile") or rb.line(f, table) is None
            print("\n".join(_file_block(rb, f, None if whole else table)))
        return 0
    hits = [e for e in _entries(rb) if e[0].lower() == name.lower()]
    if not hits:
        known = sorted({e[0] for e in _entries(rb)} | set(RULE_DOCS))
        import difflib
        close = difflib.get_close_matches(name, known, n=3)
        raise UserError(f"no rule or entry called {name!r}"
                        + (f"; did you mean {', '.join(close)}?" if close else
                           "; `cogmap rules list` shows them all"))
    for ename, kind, file, key, summary in hits:
        print(f"{kind} {ename}: {summary}  ({rb.source(file, key)})")
        block_key = key if kind in ("band", "policy", "profile") else key.split(".")[0]
        print("\n".join(_file_block(rb, file, block_key)))
    return 0
