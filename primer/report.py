"""The reproduction report: one ``index.html`` beside the lessons' outputs, every figure next to the
numbers the paper gives and primer's own, so a reader can compare at a glance (no network needed)."""
from __future__ import annotations

import html
from pathlib import Path

#: the paper's figure each lesson figure reproduces (None: primer's own, beyond the paper)
PAPER_FIGURE = {"fig3_profiles.png": "Fig 3", "fig4_velocity.png": "Fig 4", "fig5_torque.png": "Fig 5",
                "fig6_power_law.png": "Fig 6", "fig7_torque.png": "Fig 7", "fig8_particles.png": "Fig 8"}


def write_html_report(out: Path, rows: list, lessons: dict, seconds: float, mode: str,
                      columns=("figure", "quantity", "paper", "primer", "status")) -> Path:
    """Write ``out/index.html``: the summary table, then each lesson's figures (PNG, linked relatively).

    rows: lists of ``columns`` (the last is the status); lessons: {number: title}.
    """
    out = Path(out)
    esc = html.escape
    colour = {"ok": "#1a7f37", "FAIL": "#cf222e", "note": "#9a6700"}
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'><title>primer reproduction</title>",
        "<style>body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#1f2328}"
        "table{border-collapse:collapse;width:100%}td,th{border-bottom:1px solid #d0d7de;padding:4px 8px;text-align:left}"
        "th{background:#f6f8fa}figure{display:inline-block;margin:0.5em;vertical-align:top;max-width:520px}"
        "img{max-width:100%;border:1px solid #d0d7de}figcaption{font-size:0.9em;color:#57606a}</style></head><body>",
        f"<h1>primer — reproduction of Fernandes, Ferrás &amp; Afonso (2023)</h1>",
        f"<p>{esc(mode)} run, {seconds:.0f} s. Each lesson's numbers are in its <code>results.json</code>.</p>",
        "<h2>Paper against primer</h2><table><tr>" + "".join(f"<th>{esc(c)}</th>" for c in columns) + "</tr>",
    ]
    for row in rows:
        *cells, status = row
        parts.append("<tr>" + "".join(f"<td>{esc(str(c))}</td>" for c in cells)
                     + f"<td style='color:{colour.get(status, '#1f2328')}'><b>{esc(str(status))}</b></td></tr>")
    parts.append("</table>")
    for n, title in sorted(lessons.items()):
        folder = out / f"lesson{n}"
        pngs = sorted(folder.glob("*.png"))
        if not pngs:
            continue
        parts.append(f"<h2>Lesson {n} — {esc(title)}</h2>")
        related = [r for r in rows if any(PAPER_FIGURE.get(p.name) == r[0] for p in pngs)]
        for p in pngs:
            cap = PAPER_FIGURE.get(p.name)
            nums = "; ".join(f"{r[1]}: paper {r[2]}, primer {r[3]}" for r in related if r[0] == cap)
            caption = (f"reproduces the paper's {cap}" if cap else "primer's own figure") + (f" — {nums}" if nums else "")
            parts.append(f"<figure><a href='lesson{n}/{esc(p.name)}'><img src='lesson{n}/{esc(p.name)}' alt='{esc(p.name)}'></a>"
                         f"<figcaption><b>{esc(p.name)}</b>: {esc(caption)}</figcaption></figure>")
    parts.append("</body></html>")
    path = out / "index.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
