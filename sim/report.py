"""The report of a ``scenefam reproduce`` run: ``report.md`` and ``report.html`` set each figure
beside the paper's claim and tabulate every number the paper states against ours (rates with
their Wilson intervals, each at its scale), each cell citing the results file it was read
from; and the paper page of the documentation from a run's results."""

from __future__ import annotations

import html
import json
from pathlib import Path

from sim.io.files import write_text
from sim.rates import wilson_interval


def write_report(out: Path, chosen, results: dict, *, quick: bool) -> list[dict]:
    """Write ``out/report.md`` and ``out/report.html`` for the experiments ``chosen`` (their
    ``results.json`` records in ``results``, by name); returns the table's rows."""
    rows = _table(chosen, results)
    write_text(out / "report.md", _markdown(out, chosen, rows, quick))
    write_text(out / "report.html", _html(out, chosen, rows, quick))
    return rows


def _get(record: dict, path: str):
    value = record
    for part in path.split("/"):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def _fmt(value) -> str:
    if value is None:
        return "not run at this scale"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def _table(chosen, results: dict) -> list[dict]:
    rows = []
    for spec in chosen:
        record = results[spec.name]
        # A figure of the paper run at our quick scale is not the paper's experiment: its numbers
        # are shown with their scale, and no claim is judged from them.
        judged = spec.study or not record.get("quick")
        for row in spec.rows:
            value = _get(record, row.path)
            verdict = None
            if row.holds is not None and judged:
                try:
                    verdict = bool(row.holds(_stringkeys(record)))
                except (KeyError, TypeError):
                    verdict = None  # not measured at this scale
            why = None
            if row.why is not None and judged and _get(record, row.why.path) is not None:
                text = row.why.text(_stringkeys(record))
                why = {"text": text, "source": f"{spec.name}/results.json:{row.why.path}"} if text else None
            total = _get(record, row.of) if isinstance(row.of, str) else row.of
            if callable(total):
                total = total(_stringkeys(record))
            rows.append(
                {
                    "experiment": spec.name,
                    "quantity": row.label,
                    "paper": _rate(row.paper, row.paper_of),
                    "ours": _rate(value, total) + ("" if judged or value is None else _scale(record)),
                    "value": value,
                    "source": f"{spec.name}/results.json:{row.path}",
                    "claim": row.claim or "",
                    "holds": verdict,
                    "judged": judged,
                    "why": why,
                }
            )
    return rows


def _rate(value, total) -> str:
    """A count as a rate of its total, with its 95 % interval; anything else as it is."""
    count = value
    if isinstance(value, str):
        try:
            count = int(value)
        except ValueError:
            return value
    if total is None or isinstance(count, bool) or not isinstance(count, int) or not isinstance(total, int):
        return _fmt(value)
    low, high = wilson_interval(count, total)
    return f"{count} of {total} = {count / total:.0%} (95 % CI {low:.0%}-{high:.0%})"


def _scale(record: dict) -> str:
    """What a row was measured at where that is not the paper's scale (the quick run's smaller
    sensor or fewer starts; a row that names its resolution was measured at it), said in the
    same cell as the number."""
    options = record.get("options") or {}
    notes = []
    if isinstance(options.get("resolution"), int):
        notes.append(f"{options['resolution']}x{options['resolution']}")
    if isinstance(options.get("starts"), int):
        notes.append(f"{options['starts']} starts")
    return f" (ours at quick scale{': ' + ', '.join(notes) if notes else ''})"


def _tally(rows: list[dict]) -> str:
    claims = [r for r in rows if r["claim"]]
    held = sum(r["holds"] is True for r in claims)
    failed = sum(r["holds"] is False for r in claims)
    unjudged = sum(not r["judged"] for r in claims)
    absent = len(claims) - held - failed - unjudged
    return (
        f"Of the paper's {len(claims)} qualitative claims tabled here, {held} hold, {failed} do not hold, "
        f"{unjudged} are not judged at this scale (a quick run's numbers are not the paper's experiment) and "
        f"{absent} are not measured."
    )


def _stringkeys(value):
    """Keys as strings, as results.json writes them, for the claim checks."""
    if isinstance(value, dict):
        return {str(k): _stringkeys(v) for k, v in value.items()}
    return value


def _verdict(row: dict) -> str:
    why = " (why: below)" if row["why"] else ""
    if not row["claim"]:
        return "-" + why
    if not row["judged"]:
        return f"{row['claim']}: not judged at this scale"
    if row["holds"] is None:
        return f"{row['claim']}: not measured"
    return f"{row['claim']}: **{'holds' if row['holds'] else 'does not hold'}**{why}"


def _whys(rows: list[dict]) -> list[str]:
    """The measured causes, in Markdown: a paragraph per row that carries one."""
    lines = []
    for r in rows:
        if r["why"]:
            verdict = "" if r["holds"] is None else f" ({'holds' if r['holds'] else 'does not hold'})"
            lines += [
                "",
                f"- **{r['experiment']}, {r['claim'] or r['quantity']}**{verdict}: {r['why']['text']} "
                f"(`{r['why']['source']}`)",
            ]
    if lines:
        lines = [
            "",
            "## Why ours differs from the paper",
            "",
            "Each cause below was measured in this run, one factor at a time; the file it cites holds the numbers.",
        ] + lines
    return lines


def _summary(out: Path, name: str) -> str:
    path = out / name / "summary.txt"
    return path.read_text().strip() if path.exists() else ""


QUICK_NOTE = (
    "A quick run: a figure whose numbers say '(ours at quick scale)' ran smaller than the paper's experiment "
    "and judges no claim; every other figure ran at the paper's scale. Our own studies are left to the full "
    "run, scenefam reproduce -o DIR, unless named in --only."
)


def _markdown(out: Path, chosen, rows: list[dict], quick: bool) -> str:
    lines = [
        f"# scenefam reproduction of Gaffin & Brayfield (2016){' (quick scale)' if quick else ''}",
        "",
        "Each figure stands beside the claim of the paper it tests. Where ours differs it says so: nothing is "
        "tuned to match.",
        "",
        _tally(rows),
        "",
        *([QUICK_NOTE, ""] if quick else []),
        "## Numbers the paper states, and ours",
        "",
        "| experiment | quantity | paper | ours | qualitative claim | source |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['experiment']} | {r['quantity']} | {r['paper']} | {r['ours']} | {_verdict(r)} | `{r['source']}` |"
        )
    lines += _whys(rows)
    for spec in chosen:
        name = spec.name
        lines += [
            "",
            f"## {name}",
            "",
            f"Paper's claim: {spec.claim}",
            "",
            f"![{name}]({name}/{spec.figure})",
            "",
            "```",
            _summary(out, name),
            "```",
        ]
    return "\n".join(lines) + "\n"


def paper_page(out_dir) -> str:
    """The documentation's page of the paper beside our results, written from the results files
    of a ``reproduce`` run in ``out_dir`` (every experiment that has one), never typed."""
    from sim.experiments import experiments

    out = Path(out_dir)
    chosen = [spec for spec in experiments().values() if (out / spec.name / "results.json").exists()]
    if not chosen:
        raise ValueError(f"out_dir={str(out)!r} holds no experiment's results.json: run scenefam reproduce -o DIR")
    results = {spec.name: json.loads((out / spec.name / "results.json").read_text()) for spec in chosen}
    rows = _table(chosen, results)
    figures = [spec for spec in chosen if not results[spec.name].get("quick")]
    lines = [
        "# The paper beside our results",
        "",
        f"Generated by `tools/paper_page.py` from the results files of one `scenefam reproduce` run "
        f"({len(figures)} of its {len(chosen)} experiments at the paper's scale, our own studies at their quick "
        "scale); each number cites the file it was read from. Where ours differs it says so: nothing is tuned "
        "to match.",
        "",
        _tally(rows),
        "",
        "| experiment | quantity | paper | ours | qualitative claim | source |",
        "|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['experiment']} | {r['quantity']} | {r['paper']} | {r['ours']} | {_verdict(r)} | `{r['source']}` |"
        for r in rows
    ]
    lines += _whys(rows)
    for spec in chosen:
        lines += [
            "",
            f"## {spec.name}",
            "",
            f"Paper's claim: {spec.claim}",
            "",
            "```text",
            _summary(out, spec.name),
            "```",
        ]
    return "\n".join(lines) + "\n"


def _html(out: Path, chosen, rows: list[dict], quick: bool) -> str:
    esc = html.escape
    cells = "".join(
        f"<tr><td>{esc(r['experiment'])}</td><td>{esc(r['quantity'])}</td><td>{esc(r['paper'])}</td>"
        f"<td>{esc(r['ours'])}</td><td>{esc(_verdict(r)).replace('**', '')}</td>"
        f"<td><code>{esc(r['source'])}</code></td></tr>"
        for r in rows
    )
    whys = "".join(
        f"<li><b>{esc(r['experiment'])}, {esc(r['claim'] or r['quantity'])}</b>: {esc(r['why']['text'])} "
        f"(<code>{esc(r['why']['source'])}</code>)</li>"
        for r in rows
        if r["why"]
    )
    whys = f"<h2>Why ours differs from the paper</h2><ul>{whys}</ul>" if whys else ""
    sections = "".join(
        f"<h2>{spec.name}</h2><p><b>Paper's claim:</b> {esc(spec.claim)}</p>"
        f'<img src="{spec.name}/{spec.figure}" style="max-width:100%"><pre>{esc(_summary(out, spec.name))}</pre>'
        for spec in chosen
    )
    return (
        '<!doctype html><html><head><meta charset="utf-8"><title>scenefam reproduction</title>'
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}td,th{border:1px solid #ccc;"
        "padding:3px 6px}table{border-collapse:collapse}</style></head><body>"
        f"<h1>scenefam reproduction of Gaffin &amp; Brayfield (2016){' (quick scale)' if quick else ''}</h1>"
        "<p>Each figure stands beside the claim of the paper it tests. Where ours differs it says so: nothing "
        f"is tuned to match.</p><p><b>{esc(_tally(rows))}</b></p>{f'<p>{esc(QUICK_NOTE)}</p>' if quick else ''}"
        "<h2>Numbers the paper states, and ours</h2>"
        "<table><tr><th>experiment</th>"
        "<th>quantity</th><th>paper</th><th>ours</th><th>qualitative claim</th><th>source</th></tr>"
        f"{cells}</table>{whys}{sections}</body></html>\n"
    )
